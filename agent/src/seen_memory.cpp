#include "mapless/agent/seen_memory.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <string>

#include "mapless/common/status.hpp"

namespace mapless {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;
// A point this close outside a polygon still counts as inside it (quantisation of the ranges).
constexpr float kInsideMarginM = 0.05f;
// Sampling of polygons and discs for areas: radial and grid steps, metres.
constexpr float kSampleStepM = 0.2f;
// A beam that goes on this far past the radius saw free space beyond the seen region.
constexpr float kOpeningBeyondM = 0.2f;
// Openings sit this far past the radius, along the middle beam of their run.
constexpr float kOpeningPlaceM = 0.3f;
// Runs of far beams shorter than this are gaps a robot could not pass; longer ones are cut into
// pieces of at most kMaxRunBeams, an opening each.
constexpr int kMinRunBeams = 5;
constexpr int kMaxRunBeams = 30;
// Adjacent beams whose ranges differ by more than this pass an edge that hides something, metres.
constexpr float kJumpM = 0.6f;
constexpr int kJumpBeams = 3;
// Slots of the table of teammates' viewpoints the keep rule refused (a power of two).
constexpr size_t kRejectedSlots = 1024;
// Slots of the table of teammates' openings refused (a power of two).
constexpr size_t kRefusedOpeningSlots = 1024;
// Changes of the kept viewpoints remembered (changed_near_since): a few a tick for each teammate.
constexpr size_t kChangeLog = 256;
// Rounding allowance of the tests of which polygons can reach a point, metres: a polygon left out
// by them must be one that could not answer "inside", however the sample's sums round.
constexpr float kReachSlackM = 0.01f;

// atan2 in degrees, [0, 360), within 1e-3 degrees (a polynomial on the octant): the sector of a
// point is asked for millions of times per episode, and libm's atan2f was a fifth of the time.
float angle_deg(float dy, float dx) {
  const float ax = std::abs(dx), ay = std::abs(dy);
  const float mx = std::max(ax, ay), mn = std::min(ax, ay);
  // At the origin a = 0 gives 0 degrees with no branch (loops over samples vectorise).
  const float a = mx > 0.0f ? mn / mx : 0.0f, q = a * a;
  float r = ((-0.0464964749f * q + 0.15931422f) * q - 0.327622764f) * q * a + a;
  if (ay > ax) r = 0.5f * kPi - r;
  if (dx < 0.0f) r = kPi - r;
  float deg = r * (180.0f / kPi);
  if (dy < 0.0f) deg = 360.0f - deg;
  return deg >= 360.0f ? deg - 360.0f : deg;
}

// The sector of direction (dx, dy) among `sectors` centred on 0, 360/sectors ... degrees. deg is
// in [0, 360), so the quotient is at most `sectors` and one subtraction wraps it: no modulo, so
// that the loops over samples (cover_samples) vectorise with the same arithmetic.
inline int sector_at(float dx, float dy, int sectors) {
  const float deg = angle_deg(dy, dx);
  const float width = 360.0f / static_cast<float>(sectors);
  const int s = static_cast<int>((deg + 0.5f * width) / width);
  return s >= sectors ? s - sectors : s;
}

std::string range_text(const char* field, double v, const char* range) {
  return std::string("exploration.seen.") + field + " = " + std::to_string(v) + ": expected " + range;
}

}  // namespace

SeenMemory::SeenMemory(const config::SeenConfig& config, double radius_m)
    : capacity_(config.viewpoints()),
      sectors_(config.sectors()),
      opening_capacity_(config.openings()),
      broadcast_(config.broadcast_viewpoints() > 0 ? config.broadcast_viewpoints() : config.viewpoints()),
      quantile_(static_cast<float>(config.sector_quantile())),
      min_gain_m2_(static_cast<float>(config.min_gain_m2())),
      merge_m_(static_cast<float>(config.opening_merge_m())),
      opening_radius_m_(static_cast<float>(config.opening_radius_m())),
      min_share_(static_cast<float>(config.min_unseen_share())),
      free_beyond_m_(static_cast<float>(config.free_beyond_m())),
      radius_m_(static_cast<float>(radius_m)) {
  if (capacity_ < 1 || capacity_ > kMaxSeenMemoryViewpoints)
    throw BuildError(range_text("viewpoints", capacity_,
                                ("1 to " + std::to_string(kMaxSeenMemoryViewpoints) + " for a memory").c_str()));
  if (sectors_ < 4 || sectors_ > kNumBeams || kNumBeams % sectors_ != 0) {
    throw BuildError(range_text("sectors", sectors_, "a divisor of 360 from 4 to 360"));
  }
  if (config.broadcast_viewpoints() < 0 || broadcast_ > capacity_) {
    throw BuildError(range_text("broadcast_viewpoints", config.broadcast_viewpoints(), "0 (all) to seen.viewpoints"));
  }
  if (opening_capacity_ < 0 || opening_capacity_ > kMaxSeenMemoryOpenings)
    throw BuildError(
        range_text("openings", opening_capacity_, ("0 to " + std::to_string(kMaxSeenMemoryOpenings)).c_str()));
  if (!(quantile_ >= 0.0f && quantile_ <= 1.0f)) throw BuildError(range_text("sector_quantile", quantile_, "[0, 1]"));
  if (!(min_gain_m2_ >= 0.0f && min_gain_m2_ <= 100.0f))
    throw BuildError(range_text("min_gain_m2", min_gain_m2_, "[0, 100]"));
  if (!(merge_m_ >= 0.0f && merge_m_ <= 10.0f)) throw BuildError(range_text("opening_merge_m", merge_m_, "[0, 10]"));
  if (!(opening_radius_m_ > 0.0f && opening_radius_m_ <= 10.0f)) {
    throw BuildError(range_text("opening_radius_m", opening_radius_m_, "(0, 10]"));
  }
  if (!(min_share_ >= 0.0f && min_share_ <= 1.0f))
    throw BuildError(range_text("min_unseen_share", min_share_, "[0, 1]"));
  if (!(free_beyond_m_ >= 0.0f && free_beyond_m_ <= 10.0f))
    throw BuildError(range_text("free_beyond_m", free_beyond_m_, "[0, 10]"));
  if (!(radius_m_ > 0.0f)) throw BuildError("seen memory: the exploration radius must be > 0 m");
  positions_.reserve(static_cast<size_t>(capacity_));
  ranges_.reserve(static_cast<size_t>(capacity_ * sectors_));
  openings_.reserve(static_cast<size_t>(opening_capacity_));
  unique_state_.reserve(static_cast<size_t>(capacity_));
  unique_m2_.reserve(static_cast<size_t>(capacity_));
  scratch_near_.reserve(static_cast<size_t>(capacity_));
  scratch_by_distance_.reserve(static_cast<size_t>(capacity_));
  scratch_d2_.reserve(static_cast<size_t>(capacity_));
  scratch_reaches_.reserve(static_cast<size_t>(capacity_));
  rejected_.assign(kRejectedSlots, {});
  rejected_ranges_.assign(kRejectedSlots * static_cast<size_t>(sectors_), 0);
  changes_.assign(kChangeLog, {});
  opening_checked_.reserve(static_cast<size_t>(opening_capacity_));
  refused_openings_.assign(kRefusedOpeningSlots, {});
  scratch_ranges_.resize(static_cast<size_t>(sectors_));
  scratch_beams_.reserve(kNumBeams);
  samples_.range_m.resize(static_cast<size_t>(sectors_));
  const float width = 2.0f * kPi / static_cast<float>(sectors_);
  for (int s = 0; s < sectors_; ++s) {
    for (const float off : {-0.25f, 0.25f}) {
      const float a = (static_cast<float>(s) + off) * width;
      ray_dirs_.push_back({std::cos(a), std::sin(a)});
    }
  }
  // Accumulated as the sampling loops once accumulated them, so the samples lie where they did.
  for (float r = 0.5f * kSampleStepM; r <= radius_m_; r += kSampleStepM) sample_r_.push_back(r);
  // Room for the most samples a question has (a polygon's or an opening's disc), so that no
  // question allocates once the memory is built.
  const int disc_side = 2 * static_cast<int>(std::floor(opening_radius_m_ / kSampleStepM)) + 1;
  const size_t most =
      std::max(2 * static_cast<size_t>(sectors_) * sample_r_.size(), static_cast<size_t>(disc_side * disc_side));
  for (auto* v : {&samples_.x, &samples_.y, &samples_.r, &samples_.ox, &samples_.oy}) v->reserve(most);
  samples_.covered.reserve(most);
  samples_.in.reserve(most);
  samples_.open.reserve(most);
}

void SeenMemory::reset() {
  ++version_;
  reset_version_ = version_;
  positions_.clear();
  ranges_.clear();
  min_range_.clear();
  max_range_.clear();
  cursor_ = 0;
  unique_state_.clear();
  unique_m2_.clear();
  openings_.clear();
  opening_checked_.clear();
}

void SeenMemory::compress(std::span<const float, kNumBeams> scan_m, std::span<std::uint8_t> out) const {
  const int per = kNumBeams / sectors_;
  const float far = radius_m_ + free_beyond_m_;
  for (int s = 0; s < sectors_; ++s) {
    auto& beams = scratch_beams_;
    beams.clear();
    for (int k = 0; k < per; ++k) {
      // Sector s is centred on beam s * per, as the zones are.
      const int b = ((s * per - per / 2 + k) % kNumBeams + kNumBeams) % kNumBeams;
      const float r = scan_m[static_cast<size_t>(b)];
      beams.push_back(std::isfinite(r) ? std::min(r, far) : far);
    }
    const auto q = static_cast<size_t>(std::lround(quantile_ * static_cast<float>(per - 1)));
    std::nth_element(beams.begin(), beams.begin() + static_cast<std::ptrdiff_t>(q), beams.end());
    // The quantile of the beams cut at the radius is this one cut there: one pass answers both
    // how far the polygon goes and whether the sector saw free space past its edge.
    const float reach = std::max(0.0f, beams[q]);
    const float r = std::min(reach, radius_m_);
    const long top = free_beyond_m_ > 0.0f && reach < far ? 254L : 255L;
    out[static_cast<size_t>(s)] = static_cast<std::uint8_t>(std::clamp(std::lround(r / radius_m_ * 255.0f), 0L, top));
  }
}

float SeenMemory::sector_range_m(int i, int s) const { return range_m(ranges_[static_cast<size_t>(i * sectors_ + s)]); }

bool SeenMemory::free_beyond(int i, int s) const {
  const std::uint8_t b = ranges_[static_cast<size_t>(i * sectors_ + s)];
  return free_beyond_m_ > 0.0f ? b == 255 : range_m(b) >= radius_m_ - 0.05f;
}

int SeenMemory::sector_of(float dx, float dy) const { return sector_at(dx, dy, sectors_); }

float SeenMemory::range_towards_m(int i, Point2 p) const {
  const Point2 v = positions_[static_cast<size_t>(i)];
  return sector_range_m(i, sector_of(p.x - v.x, p.y - v.y));
}

bool SeenMemory::inside_polygon(Point2 v, std::span<const std::uint8_t> ranges, Point2 p, float margin_m) const {
  const float dx = p.x - v.x, dy = p.y - v.y;
  const float d2 = dx * dx + dy * dy;
  const float reach = radius_m_ + margin_m;
  if (d2 > reach * reach) return false;
  if (d2 < 1e-6f) return true;
  const float r = range_m(ranges[static_cast<size_t>(sector_of(dx, dy))]) + margin_m;
  return d2 <= r * r;
}

bool SeenMemory::inside(int i, Point2 p, float margin_m) const {
  // The same answer as the polygon's, by its smallest and largest range first, with the same
  // arithmetic as inside_polygon's, so no point near an edge is answered otherwise (past the
  // largest range inside_polygon's reach test and its test at the centre decide nothing more).
  const auto u = static_cast<size_t>(i);
  const float dx = p.x - positions_[u].x, dy = p.y - positions_[u].y;
  const float d2 = dx * dx + dy * dy;
  const float lo = range_m(min_range_[u]) + margin_m;
  if (d2 <= lo * lo) return true;
  const float hi = range_m(max_range_[u]) + margin_m;
  if (d2 > hi * hi) return false;
  const float r = sector_range_m(i, sector_of(dx, dy)) + margin_m;
  return d2 <= r * r;
}

bool SeenMemory::seen(Point2 p) const {
  for (int i = 0; i < viewpoint_count(); ++i) {
    if (inside(i, p, kInsideMarginM)) return true;
  }
  return false;
}

void SeenMemory::polygon_samples(Point2 v, std::span<const std::uint8_t> ranges, bool outermost_only) const {
  // Two rays per sector, at a quarter of its width either side of its centre (ray_dirs_), sampled
  // every kSampleStepM along them (sample_r_).
  auto& q = samples_;
  q.x.clear();
  q.y.clear();
  q.r.clear();
  for (int s = 0; s < sectors_; ++s) {
    const float range = range_m(ranges[static_cast<size_t>(s)]);
    for (int side = 0; side < 2; ++side) {
      const Point2 d = ray_dirs_[static_cast<size_t>(2 * s + side)];
      size_t k = 0;
      if (outermost_only) {
        while (k + 1 < sample_r_.size() && sample_r_[k + 1] <= range) ++k;
      }
      for (; k < sample_r_.size() && sample_r_[k] <= range; ++k) {
        const float r = sample_r_[k];
        q.x.push_back(v.x + r * d.x);
        q.y.push_back(v.y + r * d.y);
        q.r.push_back(r);
      }
    }
  }
}

size_t SeenMemory::cover_samples(std::span<const int> candidates) const {
  auto& q = samples_;
  const size_t n = q.x.size();
  q.covered.assign(n, 0);
  q.open.resize(n);
  q.ox.resize(n);
  q.oy.resize(n);
  q.in.resize(n);
  for (size_t k = 0; k < n; ++k) {
    q.open[k] = static_cast<int>(k);
    q.ox[k] = q.x[k];
    q.oy[k] = q.y[k];
  }
  size_t open = n;
  // Polygon by polygon over the samples not yet covered: the same point test as inside()'s, each
  // sample at once, with no branch (which polygon covers a sample does not change whether one does).
  const int sectors = sectors_;
  for (const int j : candidates) {
    if (open == 0) break;
    const auto u = static_cast<size_t>(j);
    const float px = positions_[u].x, py = positions_[u].y;
    const float lo = range_m(min_range_[u]) + kInsideMarginM;
    const float hi = range_m(max_range_[u]) + kInsideMarginM;
    const float lo2 = lo * lo, hi2 = hi * hi;
    float* rm = q.range_m.data();
    for (int s = 0; s < sectors; ++s)
      rm[s] = range_m(ranges_[u * static_cast<size_t>(sectors) + static_cast<size_t>(s)]) + kInsideMarginM;
    const float* ox = q.ox.data();
    const float* oy = q.oy.data();
    std::int32_t* in = q.in.data();
    for (size_t k = 0; k < open; ++k) {
      const float dx = ox[k] - px, dy = oy[k] - py;
      const float d2 = dx * dx + dy * dy;
      const float r = rm[sector_at(dx, dy, sectors)];
      in[k] = (d2 <= lo2) | ((d2 <= hi2) & (d2 <= r * r));
    }
    size_t kept = 0;
    for (size_t k = 0; k < open; ++k) {
      if (in[k]) {
        q.covered[static_cast<size_t>(q.open[k])] = 1;
      } else {
        q.open[kept] = q.open[k];
        q.ox[kept] = q.ox[k];
        q.oy[kept] = q.oy[k];
        ++kept;
      }
    }
    open = kept;
  }
  return open;
}

float SeenMemory::uncovered_area_m2(std::span<const int> candidates) const {
  cover_samples(candidates);
  // Each uncovered sample stands for its ring segment's area, added in the samples' order.
  const float width = 2.0f * kPi / static_cast<float>(sectors_);
  float area = 0.0f;
  for (size_t k = 0; k < samples_.r.size(); ++k) {
    const float r = samples_.r[k];
    if (!samples_.covered[k]) area += r * kSampleStepM * 0.5f * width;
  }
  return area;
}

void SeenMemory::near_viewpoints(Point2 at, float extent_m, std::vector<int>& out) const {
  auto& by_distance = scratch_by_distance_;
  by_distance.clear();
  // Every viewpoint's distance and reach first, in a loop with no branch (it vectorises), then
  // the ones that reach.
  const auto n = static_cast<size_t>(viewpoint_count());
  scratch_d2_.resize(n);
  scratch_reaches_.resize(n);
  float* d2s = scratch_d2_.data();
  std::int32_t* reaches = scratch_reaches_.data();
  const Point2* w = positions_.data();
  const std::uint8_t* hi = max_range_.data();
  for (size_t j = 0; j < n; ++j) {
    const float d2 = (w[j].x - at.x) * (w[j].x - at.x) + (w[j].y - at.y) * (w[j].y - at.y);
    const float reach = extent_m + (range_m(hi[j]) + kInsideMarginM + kReachSlackM);
    d2s[j] = d2;
    reaches[j] = d2 <= reach * reach;
  }
  for (size_t j = 0; j < n; ++j) {
    if (reaches[j]) by_distance.emplace_back(d2s[j], static_cast<int>(j));
  }
  // Nearest first: the points asked about lie around `at`, so the nearest viewpoints are the
  // likeliest to hold them and a "seen" is answered after fewer polygons (the answer is the same
  // in any order).
  std::sort(by_distance.begin(), by_distance.end());
  out.clear();
  for (const auto& [d2, j] : by_distance) out.push_back(j);
}

float SeenMemory::reach_m(int j) const {
  return range_m(max_range_[static_cast<size_t>(j)]) + kInsideMarginM + kReachSlackM;
}

float SeenMemory::unseen_area_m2(Point2 position, std::span<const std::uint8_t> ranges) const {
  // Its samples lie within its largest range of `position`, and a viewpoint covers only points
  // within its own largest range and the margin: the others need not be asked.
  near_viewpoints(position, range_m(*std::max_element(ranges.begin(), ranges.end())), scratch_near_);
  polygon_samples(position, ranges);
  return uncovered_area_m2(scratch_near_);
}

float SeenMemory::unique_area_m2(int i) const {
  if (unique_state_[static_cast<size_t>(i)] == kUniqueExact) return unique_m2_[static_cast<size_t>(i)];
  const Point2 v = positions_[static_cast<size_t>(i)];
  const auto& near = others_near(i);
  const auto ranges =
      std::span<const std::uint8_t>(ranges_).subspan(static_cast<size_t>(i * sectors_), static_cast<size_t>(sectors_));
  polygon_samples(v, ranges);
  const float area = uncovered_area_m2(near);
  unique_m2_[static_cast<size_t>(i)] = area;
  unique_state_[static_cast<size_t>(i)] = kUniqueExact;
  return area;
}

const std::vector<int>& SeenMemory::others_near(int i) const {
  // Only viewpoints whose polygons reach into this one's can cover any of it.
  near_viewpoints(positions_[static_cast<size_t>(i)], range_m(max_range_[static_cast<size_t>(i)]), scratch_near_);
  scratch_near_.erase(std::remove(scratch_near_.begin(), scratch_near_.end(), i), scratch_near_.end());
  return scratch_near_;
}

bool SeenMemory::fully_covered(int i) const {
  const auto u = static_cast<size_t>(i);
  if (unique_state_[u] == kUniqueExact) return unique_m2_[u] == 0.0f;
  if (unique_state_[u] == kUniquePositive) return false;
  const Point2 v = positions_[u];
  const auto& near = others_near(i);
  // The samples of unique_area_m2, each with a positive share of the area: the area is 0 exactly
  // when every one is covered. The outermost of each ray first: where one is left uncovered,
  // it is most often one of those.
  const auto ranges =
      std::span<const std::uint8_t>(ranges_).subspan(u * static_cast<size_t>(sectors_), static_cast<size_t>(sectors_));
  polygon_samples(v, ranges, true);
  bool covered = cover_samples(near) == 0;
  if (covered) {
    polygon_samples(v, ranges);
    covered = cover_samples(near) == 0;
  }
  if (!covered) {
    unique_state_[u] = kUniquePositive;
    return false;
  }
  unique_m2_[u] = 0.0f;
  unique_state_[u] = kUniqueExact;
  return true;
}

void SeenMemory::changed(Point2 at, std::uint8_t max_range) {
  // Called just before the change's ++version_: it is logged with the version it makes.
  const float extent = range_m(max_range);
  changes_[static_cast<size_t>(changes_written_ % kChangeLog)] = {at, extent + kInsideMarginM + kReachSlackM,
                                                                  version_ + 1};
  ++changes_written_;
  // A polygon added or removed at `at` changes the own areas of those it can overlap: those whose
  // largest range and its own reach each other (the same test as unique_area_m2's neighbours).
  for (int j = 0; j < viewpoint_count(); ++j) {
    const Point2 w = positions_[static_cast<size_t>(j)];
    const float reach = extent + reach_m(j);
    if ((w.x - at.x) * (w.x - at.x) + (w.y - at.y) * (w.y - at.y) <= reach * reach)
      unique_state_[static_cast<size_t>(j)] = kUniqueStale;
  }
}

bool SeenMemory::changed_near_since(Point2 p, float extent_m, std::uint64_t since) const {
  if (since < reset_version_) return true;
  if (since >= version_) return false;
  const std::uint64_t n = std::min<std::uint64_t>(changes_written_, kChangeLog);
  for (std::uint64_t k = 0; k < n; ++k) {
    const Change& c = changes_[static_cast<size_t>((changes_written_ - 1 - k) % kChangeLog)];
    if (c.version <= since) return false;
    const float reach = extent_m + c.reach_m;
    if ((c.at.x - p.x) * (c.at.x - p.x) + (c.at.y - p.y) * (c.at.y - p.y) <= reach * reach) return true;
  }
  // Every change since `since` was asked only if the log never wrapped.
  return changes_written_ > kChangeLog;
}

bool SeenMemory::keep(Point2 position, std::span<const std::uint8_t> ranges) {
  return keep_with_gain(position, ranges, unseen_area_m2(position, ranges));
}

bool SeenMemory::keep_with_gain(Point2 position, std::span<const std::uint8_t> ranges, float gain) {
  const auto [lo, hi] = std::minmax_element(ranges.begin(), ranges.end());
  // A scan that adds little is still worth keeping if it closes an opening.
  bool covers_opening = false;
  for (const auto& o : openings_)
    covers_opening = covers_opening || inside_polygon(position, ranges, o.position, kInsideMarginM);
  if (gain < min_gain_m2_ && !covers_opening) return false;
  if (viewpoint_count() < capacity_) {
    positions_.push_back(position);
    ranges_.insert(ranges_.end(), ranges.begin(), ranges.end());
    min_range_.push_back(*lo);
    max_range_.push_back(*hi);
    unique_state_.push_back(kUniqueStale);
    unique_m2_.push_back(0.0f);
    changed(position, *hi);
    ++version_;
    return true;
  }
  // Full: the viewpoint that the others cover most goes (the first of the most covered), if the
  // new one adds more than it does. Most often some viewpoint is covered whole: the first such is
  // the one, found without the exact areas of those before it.
  int worst = -1;
  float worst_area = 0.0f;
  for (int i = 0; i < viewpoint_count() && worst < 0; ++i) {
    if (fully_covered(i)) worst = i;
  }
  if (worst < 0) {
    for (int i = 0; i < viewpoint_count(); ++i) {
      const float a = unique_area_m2(i);
      if (worst < 0 || a < worst_area) {
        worst = i;
        worst_area = a;
      }
    }
  }
  if (!(gain > worst_area) && !covers_opening) return false;
  const Point2 gone = positions_[static_cast<size_t>(worst)];
  const std::uint8_t gone_max = max_range_[static_cast<size_t>(worst)];
  positions_[static_cast<size_t>(worst)] = position;
  std::copy(ranges.begin(), ranges.end(), ranges_.begin() + static_cast<std::ptrdiff_t>(worst * sectors_));
  min_range_[static_cast<size_t>(worst)] = *lo;
  max_range_[static_cast<size_t>(worst)] = *hi;
  changed(gone, gone_max);
  changed(position, *hi);
  ++version_;
  return true;
}

float SeenMemory::unseen_share(Point2 p, float* area_m2) const {
  const int n = static_cast<int>(std::floor(opening_radius_m_ / kSampleStepM));
  const float r2 = opening_radius_m_ * opening_radius_m_;
  // The samples lie within the disc: only viewpoints that reach into it can cover them.
  near_viewpoints(p, opening_radius_m_, scratch_near_);
  auto& q = samples_;
  q.x.clear();
  q.y.clear();
  for (int iy = -n; iy <= n; ++iy) {
    for (int ix = -n; ix <= n; ++ix) {
      const float dx = static_cast<float>(ix) * kSampleStepM, dy = static_cast<float>(iy) * kSampleStepM;
      if (dx * dx + dy * dy > r2) continue;
      q.x.push_back(p.x + dx);
      q.y.push_back(p.y + dy);
    }
  }
  const auto total = static_cast<int>(q.x.size());
  const auto unseen = static_cast<int>(cover_samples(scratch_near_));
  if (area_m2) *area_m2 = static_cast<float>(unseen) * kSampleStepM * kSampleStepM;
  return total > 0 ? static_cast<float>(unseen) / static_cast<float>(total) : 0.0f;
}

void SeenMemory::refresh_openings() {
  // An opening's seen test and unseen share read only the viewpoints that reach into its disc:
  // where none of those changed since it was last asked, the answers are the same as then.
  const float reach = opening_radius_m_;
  size_t out = 0;
  for (size_t i = 0; i < openings_.size(); ++i) {
    Opening o = openings_[i];
    if (changed_near_since(o.position, reach, opening_checked_[i])) {
      if (seen(o.position)) continue;  // closed: covered by a viewpoint
      float area = 0.0f;
      if (unseen_share(o.position, &area) < min_share_) continue;  // suppressed: little unseen behind it
      o.utility_m2 = area;
    }
    openings_[out] = o;
    opening_checked_[out] = version_;
    ++out;
  }
  openings_.resize(out);
  opening_checked_.resize(out);
}

void SeenMemory::consider_opening(const Opening& o) {
  if (opening_capacity_ == 0) return;
  // The cheap refusal first (either refusal alone decides, so their order changes nothing).
  for (const auto& k : openings_) {
    const float dx = k.position.x - o.position.x, dy = k.position.y - o.position.y;
    if (dx * dx + dy * dy < merge_m_ * merge_m_) return;
  }
  // Teammates send their openings every tick: one refused as seen or as worth too little is
  // refused again while no viewpoint near it changes, without sampling its disc.
  const float reach = opening_radius_m_;
  RefusedOpening& refused = refused_openings_[point_hash(o.position) & (kRefusedOpeningSlots - 1)];
  if (refused.version != 0 && refused.position.x == o.position.x && refused.position.y == o.position.y &&
      !changed_near_since(o.position, reach, refused.version))
    return;
  float area = 0.0f;
  if (seen(o.position) || unseen_share(o.position, &area) < min_share_) {
    refused = {o.position, version_};
    return;
  }
  Opening kept = o;
  kept.utility_m2 = area;
  if (static_cast<int>(openings_.size()) < opening_capacity_) {
    openings_.push_back(kept);
    opening_checked_.push_back(version_);
    return;
  }
  auto worst = std::min_element(openings_.begin(), openings_.end(),
                                [](const Opening& a, const Opening& b) { return a.utility_m2 < b.utility_m2; });
  if (worst->utility_m2 < kept.utility_m2) {
    *worst = kept;
    opening_checked_[static_cast<size_t>(worst - openings_.begin())] = version_;
  }
}

bool SeenMemory::observe(std::span<const float, kNumBeams> scan_m, Point2 position) {
  compress(scan_m, scratch_ranges_);
  const bool kept = keep(position, scratch_ranges_);
  if (kept) refresh_openings();
  // Runs of beams that go on past the radius: free space beyond the seen region.
  const float far = radius_m_ + kOpeningBeyondM;
  const auto is_far = [&](int b) {
    const float r = scan_m[static_cast<size_t>((b % kNumBeams + kNumBeams) % kNumBeams)];
    return !std::isfinite(r) || r > far;
  };
  int start = 0;
  while (start < kNumBeams && is_far(start)) ++start;
  const bool all_far = start == kNumBeams;
  if (all_far) start = 0;
  for (int b = start; b < start + kNumBeams;) {
    if (!all_far && !is_far(b)) {
      ++b;
      continue;
    }
    int len = 0;
    while (len < kNumBeams && b + len < start + kNumBeams && (all_far || is_far(b + len))) ++len;
    if (len >= kMinRunBeams) {
      const int pieces = (len + kMaxRunBeams - 1) / kMaxRunBeams;
      for (int p = 0; p < pieces; ++p) {
        const int a = b + p * len / pieces, e = b + (p + 1) * len / pieces;
        if (e - a < kMinRunBeams) continue;
        const int mid = ((a + e) / 2) % kNumBeams;
        const float r = scan_m[static_cast<size_t>(mid)];
        const float d = std::min(radius_m_ + kOpeningPlaceM, std::isfinite(r) ? r - 0.1f : radius_m_ + kOpeningPlaceM);
        const float ang = static_cast<float>(mid) * (kPi / 180.0f);
        consider_opening({{position.x + d * std::cos(ang), position.y + d * std::sin(ang)}, position, 0.0f});
      }
    }
    b += len;
  }
  // Depth jumps: where a beam passes an edge (a door frame, a corner) that hides what lies beside
  // it, the space just past the edge along the longer beam was seen free but what it leads to was
  // not: a room behind a door that is shallower than the radius has no run of far beams.
  for (int b = 0; b < kNumBeams; ++b) {
    const int c = (b + 1) % kNumBeams;
    const float rb = scan_m[static_cast<size_t>(b)], rc = scan_m[static_cast<size_t>(c)];
    const float near = std::min(rb, rc),
                far_r = std::isfinite(rb) && std::isfinite(rc) ? std::max(rb, rc) : radius_m_ + 1.0f;
    if (!(near < radius_m_) || !(far_r - near > kJumpM)) continue;
    const int along = rb > rc ? b : c;
    // The far side must hold for kJumpBeams beams: a lone long beam slips through a diagonal
    // gap between two wall cells, which no robot passes.
    const int dir = rb > rc ? -1 : 1;
    bool wide = true;
    for (int k = 1; k < kJumpBeams && wide; ++k) {
      const float r = scan_m[static_cast<size_t>(((along + dir * k) % kNumBeams + kNumBeams) % kNumBeams)];
      wide = !std::isfinite(r) || r > near + kJumpM;
    }
    if (!wide) continue;
    const float d = std::min(near + kOpeningPlaceM, far_r - 0.1f);
    const float ang = static_cast<float>(along) * (kPi / 180.0f);
    consider_opening({{position.x + d * std::cos(ang), position.y + d * std::sin(ang)}, position, 0.0f});
  }
  return kept;
}

std::int16_t seen_position_to_wire(float m) {
  const float steps = std::round(m / kSeenPositionStepM);
  if (!(steps > -32767.0f)) return -32767;  // NaN as well: a position is finite where it is made
  if (steps > 32767.0f) return 32767;
  return static_cast<std::int16_t>(steps);
}

void SeenMemory::write_message(std::span<float> out) {
  std::fill(out.begin(), out.end(), 0.0f);
  size_t k = 0;
  const int n = std::min(viewpoint_count(), broadcast_);
  if (cursor_ >= viewpoint_count()) cursor_ = 0;
  out[k++] = static_cast<float>(n);
  for (int j = 0; j < broadcast_; ++j) {
    if (j < n) {
      const int i = (cursor_ + j) % viewpoint_count();
      out[k] = seen_position_from_wire(seen_position_to_wire(positions_[static_cast<size_t>(i)].x));
      out[k + 1] = seen_position_from_wire(seen_position_to_wire(positions_[static_cast<size_t>(i)].y));
      for (int s = 0; s < sectors_; ++s)
        out[k + 2 + static_cast<size_t>(s)] = ranges_[static_cast<size_t>(i * sectors_ + s)];
    }
    k += 2 + static_cast<size_t>(sectors_);
  }
  if (viewpoint_count() > 0) cursor_ = (cursor_ + n) % viewpoint_count();
  out[k++] = static_cast<float>(openings_.size());
  for (int i = 0; i < opening_capacity_; ++i) {
    if (i < static_cast<int>(openings_.size())) {
      const auto& o = openings_[static_cast<size_t>(i)];
      out[k] = seen_position_from_wire(seen_position_to_wire(o.position.x));
      out[k + 1] = seen_position_from_wire(seen_position_to_wire(o.position.y));
      out[k + 2] = seen_position_from_wire(seen_position_to_wire(o.anchor.x));
      out[k + 3] = seen_position_from_wire(seen_position_to_wire(o.anchor.y));
    }
    k += 4;
  }
}

bool SeenMemory::merge(std::span<const float> m) {
  if (static_cast<int>(m.size()) != message_size()) return false;
  // Every value finite: counted over the whole message without a branch (the exponent's bits all
  // set is an infinity or a NaN), so that the check vectorises; it runs on every message heard.
  std::uint32_t not_finite = 0;
  for (const float v : m) not_finite |= (std::bit_cast<std::uint32_t>(v) & 0x7f800000u) == 0x7f800000u ? 1u : 0u;
  if (not_finite) return false;
  const float nv = m[0];
  const auto vstride = 2 + static_cast<size_t>(sectors_);
  const size_t obase = 1 + static_cast<size_t>(broadcast_) * vstride;
  const float no = m[obase];
  if (nv < 0 || nv > static_cast<float>(broadcast_) || nv != std::floor(nv)) return false;
  if (no < 0 || no > static_cast<float>(opening_capacity_) || no != std::floor(no)) return false;
  std::uint32_t bad_range = 0;
  for (int i = 0; i < static_cast<int>(nv); ++i) {
    for (int s = 0; s < sectors_; ++s) {
      const float r = m[1 + static_cast<size_t>(i) * vstride + 2 + static_cast<size_t>(s)];
      bad_range |= r >= 0.0f && r <= 255.0f && r == std::floor(r) ? 0u : 1u;
    }
  }
  if (bad_range) return false;
  bool any = false;
  for (int i = 0; i < static_cast<int>(nv); ++i) {
    const size_t k = 1 + static_cast<size_t>(i) * vstride;
    const Point2 p{m[k], m[k + 1]};
    // Counted without a branch, so that the loop over the kept viewpoints vectorises.
    int known = 0;
    for (const auto& q : positions_) known += std::abs(q.x - p.x) + std::abs(q.y - p.y) < 1e-3f ? 1 : 0;
    if (known > 0) continue;
    for (int s = 0; s < sectors_; ++s)
      scratch_ranges_[static_cast<size_t>(s)] = static_cast<std::uint8_t>(m[k + 2 + static_cast<size_t>(s)]);
    // A teammate sends its viewpoints again and again; one refused while no kept viewpoint near
    // it has changed adds the same unseen area as then, without sampling its polygon again.
    const size_t slot = point_hash(p) & (kRejectedSlots - 1);
    Rejected& r = rejected_[slot];
    const auto stored = std::span<std::uint8_t>(rejected_ranges_)
                            .subspan(slot * static_cast<size_t>(sectors_), static_cast<size_t>(sectors_));
    const bool again = r.version != 0 && r.position.x == p.x && r.position.y == p.y &&
                       std::equal(stored.begin(), stored.end(), scratch_ranges_.begin()) &&
                       !changed_near_since(p, range_m(*std::max_element(stored.begin(), stored.end())), r.version);
    const float gain = again ? r.gain_m2 : unseen_area_m2(p, scratch_ranges_);
    if (keep_with_gain(p, scratch_ranges_, gain)) {
      any = true;
    } else {
      r = {p, version_, gain};
      std::copy_n(scratch_ranges_.begin(), sectors_, stored.begin());
    }
  }
  if (any) refresh_openings();
  for (int i = 0; i < static_cast<int>(no); ++i) {
    const size_t k = obase + 1 + 4 * static_cast<size_t>(i);
    consider_opening({{m[k], m[k + 1]}, {m[k + 2], m[k + 3]}, 0.0f});
  }
  return true;
}

}  // namespace mapless
