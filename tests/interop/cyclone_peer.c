/* A peer on Eclipse Cyclone DDS (an implementation mapless does not use), built from the same
 * idl/mapless_dds.idl by Cyclone's idlc, that joins a mapless run over loopback UDP.
 *
 *   cyclone_peer watch DOMAIN ROBOTS OUT.jsonl
 *       reads scans, poses, actions, trajectories (the lockstep's in batches, one sample per robot
 *       and tick for every environment), episode summaries and link figures and writes
 *       every sample as one JSON line (tests/node/cyclone_check.js compares them with the run's
 *       records); stops after the summary that says "last".
 *   cyclone_peer agent DOMAIN ROBOTS ROBOT TRAJECTORY_POINTS OUT.jsonl [SECTORS RADIUS_M]
 *       plays robot ROBOT: takes its scans, answers each with a move (the free direction with the
 *       longest beam) and broadcasts its trajectory as mapless agents do, plus malformed
 *       trajectories now and then (a NaN point, another robot's id); stops after "last". With
 *       SECTORS, each trajectory carries a memory of what was seen too: one viewpoint, where the
 *       robot stands, its scan as SECTORS ranges (each sector's nearest return within RADIUS_M),
 *       and now and then a malformed one (a range missing).
 *
 * Discovery and transport come from CYCLONEDDS_URI (tests/interop/cyclone.xml: loopback only,
 * unicast peers, no multicast). QoS: as mapless's (dds/src/qos.cpp, docs/interoperability.md). */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "mapless_dds.h"

#define MAX_ROBOTS 32
#define TAKE 64

static void die(const char* what, dds_return_t rc) {
  fprintf(stderr, "cyclone_peer: %s: %s\n", what, dds_strretcode(rc));
  exit(1);
}

static dds_entity_t check(dds_entity_t e, const char* what) {
  if (e < 0) die(what, e);
  return e;
}

/* mapless's QoS for a kind of topic (dds/src/qos.cpp): the lockstep topics reliable, keep-last 8;
 * trajectories best-effort; summaries and link figures reliable and transient-local. Readers keep
 * more than mapless's own, because this one is a slower reader of everything. */
static dds_qos_t* qos_of(const char* kind, int reader) {
  dds_qos_t* q = dds_create_qos();
  if (strcmp(kind, "trajectory") == 0) {
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, reader ? 16 : 1);
  } else {
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, reader ? 256 : 8);
  }
  if (strcmp(kind, "episode_summary") == 0 || strcmp(kind, "links") == 0)
    dds_qset_durability(q, reader ? DDS_DURABILITY_VOLATILE : DDS_DURABILITY_TRANSIENT_LOCAL);
  return q;
}

static dds_entity_t reader(dds_entity_t pp, const dds_topic_descriptor_t* desc, const char* kind, int robot) {
  char name[64];
  if (robot >= 0) snprintf(name, sizeof name, "mapless/%s/%d", kind, robot);
  else snprintf(name, sizeof name, "mapless/%s", kind);
  dds_entity_t topic = check(dds_create_topic(pp, desc, name, NULL, NULL), name);
  dds_qos_t* q = qos_of(kind, 1);
  dds_entity_t rd = check(dds_create_reader(pp, topic, q, NULL), name);
  dds_delete_qos(q);
  return rd;
}

static dds_entity_t writer(dds_entity_t pp, const dds_topic_descriptor_t* desc, const char* kind, int robot) {
  char name[64];
  snprintf(name, sizeof name, "mapless/%s/%d", kind, robot);
  dds_entity_t topic = check(dds_create_topic(pp, desc, name, NULL, NULL), name);
  dds_qos_t* q = qos_of(kind, 0);
  dds_entity_t wr = check(dds_create_writer(pp, topic, q, NULL), name);
  dds_delete_qos(q);
  return wr;
}

static int matched_publications(dds_entity_t rd) {
  dds_subscription_matched_status_t st;
  if (dds_get_subscription_matched_status(rd, &st) < 0) return 0;
  return (int)st.current_count;
}

static int matched_subscriptions(dds_entity_t wr) {
  dds_publication_matched_status_t st;
  if (dds_get_publication_matched_status(wr, &st) < 0) return 0;
  return (int)st.current_count;
}

static void floats(FILE* out, const float* v, uint32_t n) {
  fputc('[', out);
  for (uint32_t i = 0; i < n; ++i) fprintf(out, "%s%.9g", i ? "," : "", (double)v[i]);
  fputc(']', out);
}

/* Takes what a reader holds, writes it as JSON lines; returns 1 once a summary says "last". */
static int drain(dds_entity_t rd, const char* kind, FILE* out) {
  void* samples[TAKE] = {NULL};
  dds_sample_info_t infos[TAKE];
  int last = 0;
  dds_return_t n = dds_take(rd, samples, infos, TAKE, TAKE);
  if (n < 0) die("dds_take", n);
  for (int i = 0; i < n; ++i) {
    if (!infos[i].valid_data) continue;
    if (strcmp(kind, "scan") == 0) {
      const mapless_msg_LaserScanBatch* b = samples[i];
      for (uint32_t j = 0; j < b->scans._length; ++j) {
        const mapless_msg_LaserScan* s = &b->scans._buffer[j];
        fprintf(out, "{\"topic\":\"scan\",\"env\":%u,\"robot\":%u,\"session\":%" PRIu64 ",\"episode\":%u,\"tick\":%" PRIu64
                ",\"seed\":\"%" PRIu64 "\",\"x\":%.17g,\"y\":%.17g,\"theta\":%.17g,\"in_sight\":%u,\"ranges\":",
                s->env_id, s->robot_id, s->session, s->episode, s->tick, s->episode_seed, s->x_m, s->y_m, s->theta_rad, s->in_sight);
        floats(out, s->ranges_m, 360);
        fputs(",\"team_state\":", out);
        floats(out, s->team_state, 5);
        fputs("}\n", out);
      }
    } else if (strcmp(kind, "pose") == 0) {
      const mapless_msg_Pose* s = samples[i];
      fprintf(out, "{\"topic\":\"pose\",\"env\":%u,\"robot\":%u,\"episode\":%u,\"tick\":%" PRIu64 ",\"x\":%.17g,\"y\":%.17g,\"theta\":%.17g}\n",
              s->env_id, s->robot_id, s->episode, s->tick, s->x_m, s->y_m, s->theta_rad);
    } else if (strcmp(kind, "action") == 0) {
      const mapless_msg_ActionBatch* b = samples[i];
      for (uint32_t j = 0; j < b->actions._length; ++j) {
        const mapless_msg_Action* s = &b->actions._buffer[j];
        fprintf(out, "{\"topic\":\"action\",\"env\":%u,\"robot\":%u,\"episode\":%u,\"tick\":%" PRIu64 ",\"move\":%u,\"policy_version\":%u}\n",
                s->env_id, s->robot_id, s->episode, s->tick, s->move, s->policy_version);
      }
    } else if (strcmp(kind, "trajectory") == 0) {
      const mapless_msg_TrajectoryBatch* b = samples[i];
      for (uint32_t j = 0; j < b->trajectories._length; ++j) {
        const mapless_msg_Trajectory* s = &b->trajectories._buffer[j];
        fprintf(out, "{\"topic\":\"trajectory\",\"env\":%u,\"robot\":%u,\"episode\":%u,\"tick\":%" PRIu64 ",\"seq\":%" PRIu64 ",\"values\":",
                s->env_id, s->robot_id, s->episode, s->tick, s->seq);
        floats(out, s->values_m._buffer, s->values_m._length <= 128 ? s->values_m._length : 128);
        if (s->seen._length == 1) {
          /* The memory of what was seen, as the wire has it (positions in 2.5 cm steps). */
          const mapless_msg_SeenMemory* m = &s->seen._buffer[0];
          fprintf(out, ",\"seen\":{\"sectors\":%u,\"xy\":[", m->sectors);
          for (uint32_t k = 0; k < m->viewpoint_xy._length; ++k) fprintf(out, "%s%d", k ? "," : "", m->viewpoint_xy._buffer[k]);
          fputs("],\"ranges\":[", out);
          for (uint32_t k = 0; k < m->viewpoint_ranges._length; ++k) fprintf(out, "%s%u", k ? "," : "", m->viewpoint_ranges._buffer[k]);
          fputs("],\"opening_xy\":[", out);
          for (uint32_t k = 0; k < m->opening_xy._length; ++k) fprintf(out, "%s%d", k ? "," : "", m->opening_xy._buffer[k]);
          fputs("]}", out);
        }
        fputs("}\n", out);
      }
    } else if (strcmp(kind, "episode_summary") == 0) {
      const mapless_msg_EpisodeSummary* s = samples[i];
      fprintf(out, "{\"topic\":\"episode_summary\",\"env\":%u,\"episode\":%u,\"last\":%s,\"steps\":%" PRIu64
              ",\"exploration_rate\":%.9g,\"success\":%s,\"collided\":%s,\"path_length_m\":",
              s->env_id, s->episode, s->last ? "true" : "false", s->steps, (double)s->exploration_rate, s->success ? "true" : "false",
              s->collided ? "true" : "false");
      floats(out, s->path_length_m._buffer, s->path_length_m._length);
      fputs("}\n", out);
      last = last || s->last;
    } else if (strcmp(kind, "links") == 0) {
      const mapless_msg_LinkStats* s = samples[i];
      fprintf(out, "{\"topic\":\"links\",\"robot\":%u,\"sender\":%u,\"episode\":%u,\"sent\":%" PRIu64 ",\"arrived\":%" PRIu64
              ",\"decided\":%" PRIu64 ",\"let_through\":%" PRIu64 "}\n",
              s->robot_id, s->sender, s->episode, s->sent, s->arrived, s->decided, s->let_through);
    }
  }
  if (n > 0) dds_return_loan(rd, samples, n);
  return last;
}

/* Waits until every reader in `rds` has a matched writer (mapless's processes discovered). */
/* Drains every robot's scan, action, trajectory and link readers, then the pose reader. */
static void drain_robots(const dds_entity_t* scans, const dds_entity_t* actions, const dds_entity_t* trajs,
                         const dds_entity_t* links, int robots, dds_entity_t pose, FILE* out) {
  for (int r = 0; r < robots; ++r) {
    drain(scans[r], "scan", out);
    drain(actions[r], "action", out);
    drain(trajs[r], "trajectory", out);
    drain(links[r], "links", out);
  }
  drain(pose, "pose", out);
}

static void wait_matched(const dds_entity_t* rds, int n, const char* what) {
  for (int waited = 0; waited < 30000; waited += 10) {
    int all = 1;
    for (int i = 0; i < n; ++i) all = all && matched_publications(rds[i]) > 0;
    if (all) return;
    dds_sleepfor(DDS_MSECS(10));
  }
  fprintf(stderr, "cyclone_peer: no mapless %s writer was matched within 30 s\n", what);
  exit(1);
}

static int watch(int domain, int robots, const char* path) {
  FILE* out = fopen(path, "w");
  if (!out) {
    perror(path);
    return 1;
  }
  dds_entity_t pp = check(dds_create_participant((dds_domainid_t)domain, NULL, NULL), "dds_create_participant");
  dds_entity_t actions[MAX_ROBOTS], trajs[MAX_ROBOTS], links[MAX_ROBOTS], scans[MAX_ROBOTS];
  for (int r = 0; r < robots; ++r) {
    actions[r] = reader(pp, &mapless_msg_ActionBatch_desc, "action", r);
    trajs[r] = reader(pp, &mapless_msg_TrajectoryBatch_desc, "trajectory", r);
    links[r] = reader(pp, &mapless_msg_LinkStats_desc, "links", r);
  }
  dds_entity_t summary = reader(pp, &mapless_msg_EpisodeSummary_desc, "episode_summary", -1);
  dds_entity_t pose = reader(pp, &mapless_msg_Pose_desc, "pose", -1);
  /* As mapless-view does: the scan readers (which a simulator started with --observers waits for)
   * come once every agent's action writer is matched, so that no move of the first tick is missed. */
  wait_matched(actions, robots, "action");
  dds_sleepfor(DDS_MSECS(250));
  for (int r = 0; r < robots; ++r) scans[r] = reader(pp, &mapless_msg_LaserScanBatch_desc, "scan", r);
  fprintf(stderr, "cyclone_peer: watching %d robot(s) in domain %d\n", robots, domain);
  int last = 0;
  for (int idle = 0; idle < 30000;) {
    drain_robots(scans, actions, trajs, links, robots, pose, out);
    if (drain(summary, "episode_summary", out)) last = 1;
    if (last) {
      /* The agents' last link figures follow the last summary, and samples of the other topics
       * written before it may arrive after it (topics are not ordered against each other; on a
       * loaded machine the last tick's actions came after it): every reader once more. */
      dds_sleepfor(DDS_MSECS(500));
      drain_robots(scans, actions, trajs, links, robots, pose, out);
      break;
    }
    dds_sleepfor(DDS_MSECS(1));
    idle += 1;
  }
  fclose(out);
  dds_delete(pp);
  if (!last) {
    fprintf(stderr, "cyclone_peer: the run did not end within 30 s\n");
    return 1;
  }
  fprintf(stderr, "cyclone_peer: watched the run to its last episode\n");
  return 0;
}

/* The wire's position steps (2.5 cm) of a coordinate in metres. */
static int16_t steps_of(double m) { return (int16_t)lround(m / 0.025); }

static int agent(int domain, int robots, int robot, int points, const char* path, int sectors, double radius_m) {
  FILE* out = fopen(path, "w");
  if (!out) {
    perror(path);
    return 1;
  }
  if (robot < 0 || robot >= robots || points < 2 || 2 * points > 128) {
    fprintf(stderr, "cyclone_peer: bad robot %d or trajectory points %d\n", robot, points);
    return 2;
  }
  dds_entity_t pp = check(dds_create_participant((dds_domainid_t)domain, NULL, NULL), "dds_create_participant");
  dds_entity_t scan = reader(pp, &mapless_msg_LaserScanBatch_desc, "scan", robot);
  dds_entity_t summary = reader(pp, &mapless_msg_EpisodeSummary_desc, "episode_summary", -1);
  dds_entity_t traj = writer(pp, &mapless_msg_TrajectoryBatch_desc, "trajectory", robot);
  /* It listens to the others' trajectories, as a mapless agent does (a policy of its own would use
   * them; this one only counts them): the mapless agents wait until their broadcasts are heard. */
  dds_entity_t others[MAX_ROBOTS];
  uint64_t heard = 0;
  for (int r = 0; r < robots; ++r) others[r] = r == robot ? 0 : reader(pp, &mapless_msg_TrajectoryBatch_desc, "trajectory", r);
  dds_entity_t act = writer(pp, &mapless_msg_ActionBatch_desc, "action", robot);
  /* The other agents must hear this robot's trajectories before the run starts (as mapless
   * agents wait for each other), and the simulator starts once this action writer is matched. */
  for (int waited = 0; matched_subscriptions(traj) < robots - 1; waited += 10) {
    if (waited > 30000) {
      fprintf(stderr, "cyclone_peer: the other agents were not discovered within 30 s\n");
      return 1;
    }
    dds_sleepfor(DDS_MSECS(10));
  }
  float values[128] = {0};
  int held = 0;  /* points of the trajectory, newest first */
  uint64_t seq = 0, answered = 0, bad = 0;
  uint32_t episode = UINT32_MAX;
  int last = 0;
  for (int idle = 0; idle < 60000 && !last; ++idle) {
    void* samples[TAKE] = {NULL};
    dds_sample_info_t infos[TAKE];
    dds_return_t n = dds_take(scan, samples, infos, TAKE, TAKE);
    if (n < 0) die("dds_take", n);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      /* One batch per tick; this robot plays environment 0 (the run has one). */
      const mapless_msg_LaserScanBatch* batch = samples[i];
      const mapless_msg_LaserScan* s = NULL;
      for (uint32_t j = 0; j < batch->scans._length; ++j)
        if (batch->scans._buffer[j].env_id == 0) s = &batch->scans._buffer[j];
      if (s == NULL) continue;
      if (s->episode != episode || s->tick == 0) {
        episode = s->episode;
        held = 0;
        memset(values, 0, sizeof values);
      }
      /* The trajectory: the newest position first, at most `points` of them (a FIFO). */
      memmove(values + 2, values, sizeof(float) * (size_t)(2 * points - 2));
      values[0] = (float)s->x_m;
      values[1] = (float)s->y_m;
      if (held < points) ++held;
      mapless_msg_Trajectory t;
      memset(&t, 0, sizeof t);
      t.env_id = 0;
      t.robot_id = (uint16_t)robot;
      t.episode = s->episode;
      t.tick = s->tick;
      t.seq = seq++;
      t.values_m = (dds_sequence_float){(uint32_t)(2 * points), (uint32_t)(2 * points), values, false};
      /* The memory: one viewpoint here, each sector's nearest return within the radius in 255 steps. */
      mapless_msg_SeenMemory mem;
      int16_t xy[2];
      uint8_t ranges[36];
      if (sectors > 0) {
        memset(&mem, 0, sizeof mem);
        xy[0] = steps_of(s->x_m);
        xy[1] = steps_of(s->y_m);
        const int per = 360 / sectors;
        for (int k = 0; k < sectors; ++k) {
          double r = radius_m;
          for (int j = 0; j < per; ++j) {
            const double b = s->ranges_m[((k * per - per / 2 + j) % 360 + 360) % 360];
            if (isfinite(b) && b < r) r = b;
          }
          ranges[k] = (uint8_t)lround(r / radius_m * 255.0);
        }
        mem.sectors = (uint8_t)sectors;
        mem.viewpoint_xy = (dds_sequence_short){2, 2, xy, false};
        mem.viewpoint_ranges = (dds_sequence_octet){(uint32_t)sectors, (uint32_t)sectors, ranges, false};
        t.seen = (dds_sequence_mapless_msg_SeenMemory){1, 1, &mem, false};
      }
      /* Samples of the lockstep travel in batches, one per robot and tick: here of one element. */
      mapless_msg_TrajectoryBatch tb = {.robot_id = (uint16_t)robot, .part = 0, .trajectories = {1, 1, &t, false}};
      dds_return_t rc = dds_write(traj, &tb);
      if (rc < 0) die("dds_write trajectory", rc);
      /* A malformed trajectory every 10th tick: a NaN point, then another robot's id. */
      if (s->tick % 10 == 5) {
        mapless_msg_Trajectory b = t;
        mapless_msg_TrajectoryBatch bb = {.robot_id = (uint16_t)robot, .part = 0, .trajectories = {1, 1, &b, false}};
        float bad_values[128];
        memcpy(bad_values, values, sizeof(float) * (size_t)(2 * points));
        bad_values[0] = NAN;
        b.values_m._buffer = bad_values;
        dds_write(traj, &bb);
        b = t;
        b.robot_id = (uint16_t)((robot + 1) % robots);
        bb.robot_id = b.robot_id;
        dds_write(traj, &bb);
        bad += 2;
        if (sectors > 0) {
          /* A memory with a range missing: its lengths disagree. */
          mapless_msg_SeenMemory short_mem = mem;
          short_mem.viewpoint_ranges._length = (uint32_t)sectors - 1;
          b = t;
          b.seen = (dds_sequence_mapless_msg_SeenMemory){1, 1, &short_mem, false};
          bb.robot_id = (uint16_t)robot;
          dds_write(traj, &bb);
          ++bad;
        }
      }
      /* The move: the direction (+x, -x, +y, -y: beams 0, 180, 90, 270) with the longest range. */
      const int beam[4] = {0, 180, 90, 270};
      int best = 0;
      for (int m = 1; m < 4; ++m)
        if (s->ranges_m[beam[m]] > s->ranges_m[beam[best]]) best = m;
      mapless_msg_Action a;
      memset(&a, 0, sizeof a);
      a.env_id = 0;
      a.robot_id = (uint16_t)robot;
      a.episode = s->episode;
      a.tick = s->tick;
      a.move = (uint8_t)best;
      mapless_msg_ActionBatch ab = {.robot_id = (uint16_t)robot, .part = 0, .actions = {1, 1, &a, false}};
      rc = dds_write(act, &ab);
      if (rc < 0) die("dds_write action", rc);
      ++answered;
      fprintf(out, "{\"topic\":\"sent\",\"episode\":%u,\"tick\":%" PRIu64 ",\"seq\":%" PRIu64 ",\"move\":%d}\n", s->episode, s->tick,
              t.seq, best);
      idle = 0;
    }
    if (n > 0) dds_return_loan(scan, samples, n);
    for (int r = 0; r < robots; ++r) {
      if (r == robot) continue;
      void* ts[TAKE] = {NULL};
      dds_sample_info_t ti[TAKE];
      dds_return_t k = dds_take(others[r], ts, ti, TAKE, TAKE);
      for (int i = 0; i < k; ++i) heard += ti[i].valid_data ? ((const mapless_msg_TrajectoryBatch*)ts[i])->trajectories._length : 0;
      if (k > 0) dds_return_loan(others[r], ts, k);
    }
    if (drain(summary, "episode_summary", out)) last = 1;
    dds_sleepfor(DDS_MSECS(1));
  }
  /* Let the last samples reach the others, and this reader's acknowledgment of the last summary
   * reach the simulator (it answers the writer's next heartbeat), before this participant goes. */
  dds_sleepfor(DDS_MSECS(1000));
  fclose(out);
  dds_delete(pp);
  fprintf(stderr,
          "cyclone_peer: robot %d answered %" PRIu64 " scans, sent %" PRIu64 " trajectories and %" PRIu64
          " malformed ones, heard %" PRIu64 " trajectories of the others\n",
          robot, answered, seq, bad, heard);
  return last ? 0 : 1;
}

int main(int argc, char** argv) {
  if (argc == 5 && strcmp(argv[1], "watch") == 0) return watch(atoi(argv[2]), atoi(argv[3]), argv[4]);
  if ((argc == 7 || argc == 9) && strcmp(argv[1], "agent") == 0) {
    const int sectors = argc == 9 ? atoi(argv[7]) : 0;
    if (sectors < 0 || sectors > 36 || (sectors > 0 && 360 % sectors != 0)) {
      fprintf(stderr, "cyclone_peer: bad sectors %d\n", sectors);
      return 2;
    }
    return agent(atoi(argv[2]), atoi(argv[3]), atoi(argv[4]), atoi(argv[5]), argv[6], sectors, argc == 9 ? atof(argv[8]) : 1.0);
  }
  fprintf(stderr,
          "usage: cyclone_peer watch DOMAIN ROBOTS OUT.jsonl\n"
          "       cyclone_peer agent DOMAIN ROBOTS ROBOT TRAJECTORY_POINTS OUT.jsonl [SECTORS RADIUS_M]\n");
  return 2;
}
