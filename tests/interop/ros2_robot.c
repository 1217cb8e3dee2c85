/* A ROS 2 robot played on Cyclone DDS (an implementation mapless does not use), with the ROS 2
 * type names and QoS of ROS 2's middlewares, for `mapless-agent --ros2`:
 *
 *   ros2_robot DOMAIN NAMESPACE SCANS START_X START_Y MOVES goal|cmd_vel OUT.jsonl [LASER]
 *
 * It runs a grid world of its own: 0.2 m cells, the reachable cells and their laser scans read
 * from SCANS (written by `mapless export-scans`: it mirrors mapless's laser), the robot starting
 * in cell (START_X, START_Y) at its odometry origin. Every 5 ms it publishes
 * sensor_msgs/LaserScan on rt/NS/scan (best effort, keep last 5, volatile: ROS 2's sensor-data
 * QoS) and nav_msgs/Odometry on rt/NS/odom (reliable, keep last 10). It executes
 * geometry_msgs/PoseStamped goals from rt/NS/goal_pose (a goal one cell away is driven to, into
 * a wall it is not), or integrates geometry_msgs/Twist from rt/NS/cmd_vel (a robot without a
 * planner; it stops at walls, and, as base controllers do, when no command came for 100 ms). Each move it makes is a JSON line in OUT; it stops after MOVES.
 * LASER is "mirror" (default: mapless's 360 beams, one per degree) or "lidar270": a 270-degree
 * lidar of 1081 rays from -135 to +135 degrees, each reading the range of the nearest degree, so
 * that the agent must resample and has no view behind it. */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "ros2_messages.h"

#define CELL_M 0.2
#define BEAMS 360

static int width, height;
static unsigned char* reachable;
static float* scans; /* BEAMS per cell */

static void die(const char* what, dds_return_t rc) {
  fprintf(stderr, "ros2_robot: %s: %s\n", what, dds_strretcode(rc));
  exit(1);
}

static dds_entity_t check(dds_entity_t e, const char* what) {
  if (e < 0) die(what, e);
  return e;
}

static int32_t read32(FILE* f) {
  unsigned char b[4];
  if (fread(b, 1, 4, f) != 4) {
    fprintf(stderr, "ros2_robot: the scan file ends early\n");
    exit(1);
  }
  return (int32_t)((uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24);
}

static void load(const char* path) {
  FILE* f = fopen(path, "rb");
  char magic[8];
  if (!f || fread(magic, 1, 8, f) != 8 || memcmp(magic, "MLSCANS1", 8) != 0) {
    fprintf(stderr, "ros2_robot: %s is not a scan file of `mapless export-scans`\n", path);
    exit(1);
  }
  width = read32(f);
  height = read32(f);
  if (width <= 0 || height <= 0 || width > 4096 || height > 4096) {
    fprintf(stderr, "ros2_robot: %s: a map of %d x %d cells\n", path, width, height);
    exit(1);
  }
  reachable = calloc((size_t)width * (size_t)height, 1);
  scans = calloc((size_t)width * (size_t)height * BEAMS, sizeof(float));
  for (int i = 0; i < width * height; ++i) {
    int c = fgetc(f);
    if (c == EOF) {
      fprintf(stderr, "ros2_robot: the scan file ends early\n");
      exit(1);
    }
    reachable[i] = (unsigned char)c;
    if (!c) continue;
    for (int b = 0; b < BEAMS; ++b) {
      int32_t bits = read32(f);
      memcpy(&scans[(size_t)i * BEAMS + (size_t)b], &bits, 4);
    }
  }
  fclose(f);
}

static int free_cell(int x, int y) { return x >= 0 && y >= 0 && x < width && y < height && reachable[y * width + x]; }

static builtin_interfaces_msg_dds__Time_ now_stamp(void) {
  dds_time_t t = dds_time();
  builtin_interfaces_msg_dds__Time_ s = {(int32_t)(t / DDS_NSECS_IN_SEC), (uint32_t)(t % DDS_NSECS_IN_SEC)};
  return s;
}

static dds_qos_t* qos(int reliable, int depth) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  return q;
}

int main(int argc, char** argv) {
  if ((argc != 9 && argc != 10) || (strcmp(argv[7], "goal") != 0 && strcmp(argv[7], "cmd_vel") != 0) ||
      (argc == 10 && strcmp(argv[9], "mirror") != 0 && strcmp(argv[9], "lidar270") != 0)) {
    fprintf(stderr, "usage: ros2_robot DOMAIN NAMESPACE SCANS START_X START_Y MOVES goal|cmd_vel OUT.jsonl [mirror|lidar270]\n");
    return 2;
  }
  const int lidar270 = argc == 10 && strcmp(argv[9], "lidar270") == 0;
  const int domain = atoi(argv[1]);
  const char* ns = argv[2];
  load(argv[3]);
  const int sx = atoi(argv[4]), sy = atoi(argv[5]), moves = atoi(argv[6]);
  const int cmd_vel = strcmp(argv[7], "cmd_vel") == 0;
  FILE* out = fopen(argv[8], "w");
  if (!out) {
    perror(argv[8]);
    return 1;
  }
  if (!free_cell(sx, sy)) {
    fprintf(stderr, "ros2_robot: start cell (%d, %d) is not reachable\n", sx, sy);
    return 1;
  }
  /* ROS 2 participants carry their enclave in USER_DATA. */
  dds_qos_t* pq = dds_create_qos();
  dds_qset_userdata(pq, "enclave=/;", strlen("enclave=/;"));
  dds_entity_t pp = check(dds_create_participant((dds_domainid_t)domain, pq, NULL), "dds_create_participant");
  dds_delete_qos(pq);
  char name[256];
  const char* sep = ns[0] ? "/" : "";
  snprintf(name, sizeof name, "rt/%s%sscan", ns, sep);
  dds_qos_t* q = qos(0, 5);
  dds_entity_t scan_w = check(dds_create_writer(pp, check(dds_create_topic(pp, &sensor_msgs_msg_dds__LaserScan__desc, name, NULL, NULL), name), q, NULL), name);
  dds_delete_qos(q);
  snprintf(name, sizeof name, "rt/%s%sodom", ns, sep);
  q = qos(1, 10);
  dds_entity_t odom_w = check(dds_create_writer(pp, check(dds_create_topic(pp, &nav_msgs_msg_dds__Odometry__desc, name, NULL, NULL), name), q, NULL), name);
  dds_entity_t cmd_r;
  if (cmd_vel) {
    snprintf(name, sizeof name, "rt/%s%scmd_vel", ns, sep);
    cmd_r = check(dds_create_reader(pp, check(dds_create_topic(pp, &geometry_msgs_msg_dds__Twist__desc, name, NULL, NULL), name), q, NULL), name);
  } else {
    snprintf(name, sizeof name, "rt/%s%sgoal_pose", ns, sep);
    cmd_r = check(dds_create_reader(pp, check(dds_create_topic(pp, &geometry_msgs_msg_dds__PoseStamped__desc, name, NULL, NULL), name), q, NULL), name);
  }
  dds_delete_qos(q);

  int cx = sx, cy = sy, made = 0, refused = 0, linger = 100; /* loops after the last move: the agent sees it */
  double px = 0.0, py = 0.0, vx = 0.0, vy = 0.0; /* odometry frame: origin at the start cell */
  dds_time_t commanded_at = 0;
  const double dt = 0.005;
  /* The laser's range: the longest range in the file (a beam that hits nothing reads it). */
  float range_max = 0.0f;
  for (size_t i = 0; i < (size_t)width * (size_t)height * BEAMS; ++i) range_max = scans[i] > range_max ? scans[i] : range_max;
  float ranges[BEAMS];
  float lidar[1081];
  for (int loops = 0; (made < moves || linger-- > 0) && loops < 200000; ++loops) {
    /* Commands. */
    void* samples[16] = {NULL};
    dds_sample_info_t infos[16];
    dds_return_t n = dds_take(cmd_r, samples, infos, 16, 16);
    if (n < 0) die("dds_take", n);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      if (cmd_vel) {
        const geometry_msgs_msg_dds__Twist_* t = samples[i];
        vx = t->linear.x; /* the robot never turns: its frame is the odometry frame */
        vy = t->linear.y;
        commanded_at = dds_time();
      } else {
        const geometry_msgs_msg_dds__PoseStamped_* g = samples[i];
        const int tx = sx + (int)lround(g->pose.position.x / CELL_M), ty = sy + (int)lround(g->pose.position.y / CELL_M);
        const int dx = tx - cx, dy = ty - cy;
        const int dir = dx == 1 ? 0 : dx == -1 ? 1 : dy == 1 ? 2 : 3;
        if (abs(dx) + abs(dy) != 1) {
          fprintf(stderr, "ros2_robot: a goal %d, %d cells away (frame %s): not a move\n", dx, dy, g->header.frame_id);
          ++refused;
          continue;
        }
        const int blocked = !free_cell(tx, ty);
        if (!blocked) {
          cx = tx;
          cy = ty;
          px = (cx - sx) * CELL_M;
          py = (cy - sy) * CELL_M;
        }
        fprintf(out, "{\"move\":%d,\"cell\":[%d,%d],\"blocked\":%s,\"frame\":\"%s\"}\n", dir, cx, cy, blocked ? "true" : "false",
                g->header.frame_id);
        fflush(out);
        ++made;
      }
    }
    if (n > 0) dds_return_loan(cmd_r, samples, n);
    if (cmd_vel && dds_time() - commanded_at > DDS_MSECS(100)) vx = vy = 0.0;
    if (cmd_vel) {
      /* Drive; a new cell is a move, a wall ahead stops the robot. */
      const double nx = px + vx * dt, ny = py + vy * dt;
      const int ncx = sx + (int)lround(nx / CELL_M), ncy = sy + (int)lround(ny / CELL_M);
      if (!free_cell(ncx, ncy)) {
        vx = vy = 0.0;
      } else {
        if (ncx != cx || ncy != cy) {
          const int dir = ncx > cx ? 0 : ncx < cx ? 1 : ncy > cy ? 2 : 3;
          cx = ncx;
          cy = ncy;
          fprintf(out, "{\"move\":%d,\"cell\":[%d,%d],\"blocked\":false}\n", dir, cx, cy);
          fflush(out);
          ++made;
        }
        px = nx;
        py = ny;
      }
    }
    /* Odometry and the laser of the cell it is in. */
    nav_msgs_msg_dds__Odometry_ o;
    memset(&o, 0, sizeof o);
    o.header.stamp = now_stamp();
    o.header.frame_id = "odom";
    o.child_frame_id = "base_link";
    o.pose.pose.position.x = px;
    o.pose.pose.position.y = py;
    o.pose.pose.orientation.w = 1.0;
    o.twist.twist.linear.x = vx;
    o.twist.twist.linear.y = vy;
    dds_return_t rc = dds_write(odom_w, &o);
    if (rc < 0) die("dds_write odom", rc);
    memcpy(ranges, &scans[(size_t)(cy * width + cx) * BEAMS], sizeof ranges);
    sensor_msgs_msg_dds__LaserScan_ s;
    memset(&s, 0, sizeof s);
    s.header.stamp = o.header.stamp;
    s.header.frame_id = "laser";
    s.scan_time = 0.005f;
    s.range_min = 0.0f;
    s.range_max = range_max;
    if (lidar270) {
      for (int i = 0; i < 1081; ++i) {
        const int deg = ((int)lround(-135.0 + i * 0.25) + 360) % 360;
        lidar[i] = ranges[deg];
      }
      s.angle_min = (float)(-135.0 * M_PI / 180.0);
      s.angle_increment = (float)(0.25 * M_PI / 180.0);
      s.angle_max = (float)(135.0 * M_PI / 180.0);
      s.ranges._buffer = lidar;
      s.ranges._length = s.ranges._maximum = 1081;
    } else {
      s.angle_min = 0.0f;
      s.angle_increment = (float)(2.0 * M_PI / BEAMS);
      s.angle_max = s.angle_increment * (BEAMS - 1);
      s.ranges._buffer = ranges;
      s.ranges._length = s.ranges._maximum = BEAMS;
    }
    s.ranges._release = false;
    rc = dds_write(scan_w, &s);
    if (rc < 0) die("dds_write scan", rc);
    dds_sleepfor(DDS_USECS(5000));
  }
  fclose(out);
  dds_delete(pp);
  fprintf(stderr, "ros2_robot: %d moves made, %d goals refused, ended in cell (%d, %d)\n", made, refused, cx, cy);
  return made == moves ? 0 : 1;
}
