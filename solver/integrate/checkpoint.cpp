#include "solver/integrate/checkpoint.hpp"

#include "solver/io/atomic_file.hpp"

#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <stdexcept>
#include <type_traits>
#include <xxhash.h>

namespace rubble {
namespace {

constexpr char kMagic[8] = {'R', 'B', 'L', 'C', 'K', 'P', 'T', '\n'};
constexpr std::uint32_t kByteOrderMark = 0x01020304;
enum class Type : std::uint8_t { F64 = 1, I64 = 2, I32 = 3, U8 = 4, Text = 5 };

template <class T>
constexpr Type type_of() {
  if constexpr (std::is_same_v<T, double>)
    return Type::F64;
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return Type::I64;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return Type::I32;
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return Type::U8;
  else {
    static_assert(std::is_same_v<T, char>, "no checkpoint type for T");
    return Type::Text;
  }
}

class Writer {
public:
  template <class T>
  void put(const std::string& name, const T* data, std::size_t count) {
    raw(static_cast<std::uint32_t>(name.size()));
    out_.append(name);
    raw(type_of<T>());
    raw(static_cast<std::uint64_t>(count));
    out_.append(reinterpret_cast<const char*>(data), count * sizeof(T));
    ++sections_;
  }
  template <class T>
  void put(const std::string& name, const std::vector<T>& v) {
    put(name, v.data(), v.size());
  }
  void put(const std::string& name, const std::string& s) { put(name, s.data(), s.size()); }
  void put(const std::string& name, double x) { put(name, &x, 1); }
  void put(const std::string& name, std::int64_t x) { put(name, &x, 1); }
  void put(const std::string& name, const Vec3Array& a) {
    put(name + ".x", a.x);
    put(name + ".y", a.y);
    put(name + ".z", a.z);
  }
  std::string finish() const {
    std::string file(kMagic, sizeof kMagic);
    const std::uint32_t header[2] = {kCheckpointFormat, kByteOrderMark};
    file.append(reinterpret_cast<const char*>(header), sizeof header);
    const std::uint64_t n = sections_;
    file.append(reinterpret_cast<const char*>(&n), sizeof n);
    file += out_;
    const std::uint64_t sum = XXH3_64bits(file.data(), file.size());
    file.append(reinterpret_cast<const char*>(&sum), sizeof sum);
    return file;
  }

private:
  template <class T>
  void raw(T x) {
    out_.append(reinterpret_cast<const char*>(&x), sizeof x);
  }
  std::string out_;
  std::uint64_t sections_ = 0;
};

class Reader {
public:
  Reader(std::string bytes, std::filesystem::path path) : bytes_(std::move(bytes)), path_(std::move(path)) {
    const std::size_t head = sizeof kMagic + 2 * sizeof(std::uint32_t) + sizeof(std::uint64_t);
    if (bytes_.size() < head + sizeof(std::uint64_t) ||
        std::memcmp(bytes_.data(), kMagic, sizeof kMagic) != 0)
      fail("not a rubble checkpoint (bad magic or too short)");
    std::uint32_t header[2];
    std::memcpy(header, bytes_.data() + sizeof kMagic, sizeof header);
    if (header[1] != kByteOrderMark) fail("written on a machine of another byte order");
    if (header[0] > kCheckpointFormat)
      fail(fmt::format("format version {} is newer than this program's {}", header[0], kCheckpointFormat));
    std::uint64_t sum = 0;
    std::memcpy(&sum, bytes_.data() + bytes_.size() - sizeof sum, sizeof sum);
    if (XXH3_64bits(bytes_.data(), bytes_.size() - sizeof sum) != sum)
      fail("checksum mismatch (truncated or corrupted)");
    std::uint64_t n = 0;
    std::memcpy(&n, bytes_.data() + head - sizeof n, sizeof n);
    std::size_t at = head;
    const std::size_t end = bytes_.size() - sizeof sum;
    for (std::uint64_t k = 0; k < n; ++k) {
      const auto name_len = take<std::uint32_t>(at, end);
      if (name_len > end - at) fail("truncated section name");
      std::string name = bytes_.substr(at, name_len);
      at += name_len;
      const auto type = take<Type>(at, end);
      const auto count = take<std::uint64_t>(at, end);
      const std::size_t size = element_size(type);
      if (size == 0) fail(fmt::format("section '{}': unknown type {}", name, static_cast<int>(type)));
      if (count > (end - at) / size) fail(fmt::format("section '{}' is truncated", name));
      sections_[name] = {type, at, count};
      at += count * size;
    }
  }

  bool has(const std::string& name) const { return sections_.count(name) != 0; }

  template <class T>
  std::vector<T> vec(const std::string& name) const {
    const auto it = sections_.find(name);
    if (it == sections_.end()) fail(fmt::format("section '{}' is missing", name));
    if (it->second.type != type_of<T>()) fail(fmt::format("section '{}' has the wrong type", name));
    std::vector<T> v(it->second.count);
    if (!v.empty()) std::memcpy(v.data(), bytes_.data() + it->second.offset, v.size() * sizeof(T));
    return v;
  }
  template <class T>
  T one(const std::string& name) const {
    const auto v = vec<T>(name);
    if (v.size() != 1) fail(fmt::format("section '{}': expected one value, got {}", name, v.size()));
    return v[0];
  }
  std::string text(const std::string& name) const {
    const auto v = vec<char>(name);
    return {v.begin(), v.end()};
  }
  Vec3Array vec3(const std::string& name) const {
    Vec3Array a;
    a.x = vec<double>(name + ".x");
    a.y = vec<double>(name + ".y");
    a.z = vec<double>(name + ".z");
    if (a.y.size() != a.x.size() || a.z.size() != a.x.size())
      fail(fmt::format("section '{}': components of different lengths", name));
    return a;
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error(fmt::format("{}: checkpoint unusable: {}", path_.string(), why));
  }

private:
  struct Section {
    Type type;
    std::size_t offset;
    std::uint64_t count;
  };
  static std::size_t element_size(Type t) {
    switch (t) {
    case Type::F64:
    case Type::I64:
      return 8;
    case Type::I32:
      return 4;
    case Type::U8:
    case Type::Text:
      return 1;
    }
    return 0;
  }
  template <class T>
  T take(std::size_t& at, std::size_t end) const {
    if (end - at < sizeof(T)) fail("truncated section header");
    T x;
    std::memcpy(&x, bytes_.data() + at, sizeof x);
    at += sizeof x;
    return x;
  }
  std::string bytes_;
  std::filesystem::path path_;
  std::map<std::string, Section> sections_;
};

} // namespace

void checkpoint_write(const std::filesystem::path& path, const RunCheckpoint& c) {
  Writer w;
  w.put("scene_key", c.scene_key);
  w.put("threads", c.threads);
  w.put("code_version", c.code_version);
  const SimulationState& s = c.sim;
  const Particles& p = s.particles;
  w.put("p.pos", p.pos);
  w.put("p.vel", p.vel);
  w.put("p.spin", p.spin);
  w.put("p.mass", p.mass);
  w.put("p.radius", p.radius);
  w.put("p.body", p.body);
  w.put("p.origin", p.origin);
  w.put("sim.force", s.force);
  w.put("sim.torque", s.torque);
  w.put("sim.acc_grav", s.acc_grav);
  w.put("sim.vel_pred", s.vel_pred);
  w.put("sim.spin_pred", s.spin_pred);
  const NeighbourList& nl = s.neighbours;
  w.put("nl.row_start", nl.row_start);
  w.put("nl.partner", nl.partner);
  w.put("nl.built_at", nl.built_at);
  w.put("nl.builds", nl.builds);
  w.put("nl.history.tangential", nl.history.tangential);
  w.put("nl.history.tangential_live", nl.history.tangential_live);
  w.put("nl.history.rolling", nl.history.rolling);
  w.put("nl.history.twisting", nl.history.twisting);
  const ContactTotals& t = s.last_totals;
  const double totals_f[3] = {t.spring_energy, t.dissipated, t.max_overlap};
  const std::int64_t totals_i[3] = {t.max_i, t.max_j, t.n_contacts};
  w.put("sim.last_totals.f", totals_f, 3);
  w.put("sim.last_totals.i", totals_i, 3);
  w.put("sim.potential", s.potential);
  w.put("sim.dissipated", s.dissipated);
  w.put("sim.retirement_energy", s.retirement_energy);
  w.put("sim.retired", s.retired);
  std::vector<std::int64_t> event_step;
  std::vector<double> event_time;
  std::vector<std::int32_t> event_count;
  for (const RetireEvent& e : s.retire_events) {
    event_step.push_back(e.step);
    event_time.push_back(e.time);
    event_count.push_back(e.count);
  }
  w.put("sim.retire_events.step", event_step);
  w.put("sim.retire_events.time", event_time);
  w.put("sim.retire_events.count", event_count);
  w.put("sim.max_overlap", s.max_overlap);
  w.put("sim.max_overlap_step", s.max_overlap_step);
  w.put("sim.warned_overlap", static_cast<std::int64_t>(s.warned_overlap));
  w.put("sim.warnings.count", static_cast<std::int64_t>(s.warnings.size()));
  for (std::size_t k = 0; k < s.warnings.size(); ++k) w.put(fmt::format("sim.warnings.{}", k), s.warnings[k]);
  w.put("sim.step", s.step);
  w.put("sim.time", s.time);
  const SolveLoopState& l = c.loop;
  const double e0[5] = {l.e0.kinetic, l.e0.rotational, l.e0.gravitational, l.e0.spring, l.e0.dissipated};
  w.put("loop.e0", e0, 5);
  w.put("loop.L0", l.L0.data(), 3);
  w.put("loop.e_scale", l.e_scale);
  w.put("loop.l_scale", l.l_scale);
  w.put("loop.recent", l.recent);
  w.put("loop.next_check", l.next_check);
  w.put("loop.history_t", l.history_t);
  w.put("loop.history_m", l.history_m);
  w.put("loop.next_record", l.next_record);
  w.put("loop.last_snapshot", l.last_snapshot);
  w.put("loop.snapshots_written", l.snapshots_written);
  w.put("loop.t_outcome", l.t_outcome);
  w.put("loop.wall_before_s", l.wall_before_s);
  w.put("loop.checkpoints", l.checkpoints);
  file_write_atomic(path, w.finish());
}

RunCheckpoint checkpoint_read(const std::filesystem::path& path) {
  if (std::filesystem::is_directory(path))
    throw std::runtime_error(fmt::format("{}: is a directory, not a checkpoint", path.string()));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot read the checkpoint", path.string()));
  Reader r(std::string(std::istreambuf_iterator<char>(in), {}), path);
  RunCheckpoint c;
  c.scene_key = r.text("scene_key");
  c.threads = r.one<std::int64_t>("threads");
  c.code_version = r.text("code_version");
  SimulationState& s = c.sim;
  Particles& p = s.particles;
  p.pos = r.vec3("p.pos");
  p.vel = r.vec3("p.vel");
  p.spin = r.vec3("p.spin");
  p.mass = r.vec<double>("p.mass");
  p.radius = r.vec<double>("p.radius");
  p.body = r.vec<std::int32_t>("p.body");
  p.origin = r.vec<std::int32_t>("p.origin");
  const std::size_t n = p.mass.size();
  if (p.pos.size() != n || p.vel.size() != n || p.spin.size() != n || p.radius.size() != n ||
      p.body.size() != n || p.origin.size() != n)
    r.fail("particle arrays of different lengths");
  s.force = r.vec3("sim.force");
  s.torque = r.vec3("sim.torque");
  s.acc_grav = r.vec3("sim.acc_grav");
  s.vel_pred = r.vec3("sim.vel_pred");
  s.spin_pred = r.vec3("sim.spin_pred");
  NeighbourList& nl = s.neighbours;
  nl.row_start = r.vec<std::int32_t>("nl.row_start");
  nl.partner = r.vec<std::int32_t>("nl.partner");
  if (nl.row_start.size() != n + 1 || nl.row_start.front() != 0 ||
      nl.row_start.back() != static_cast<std::int32_t>(nl.partner.size()))
    r.fail("neighbour list does not match the particles");
  for (std::size_t i = 0; i < n; ++i)
    if (nl.row_start[i] > nl.row_start[i + 1]) r.fail("neighbour list rows out of order");
  for (auto j : nl.partner)
    if (j < 0 || static_cast<std::size_t>(j) >= n) r.fail("neighbour index out of range");
  nl.built_at = r.vec3("nl.built_at");
  nl.builds = r.one<std::int64_t>("nl.builds");
  nl.history.tangential = r.vec3("nl.history.tangential");
  nl.history.tangential_live = r.vec<std::uint8_t>("nl.history.tangential_live");
  nl.history.rolling = r.vec3("nl.history.rolling");
  nl.history.twisting = r.vec<double>("nl.history.twisting");
  const std::size_t pairs = nl.partner.size();
  const auto history_fits = [pairs](std::size_t size) { return size == 0 || size == pairs; };
  if (!history_fits(nl.history.tangential.size()) || !history_fits(nl.history.tangential_live.size()) ||
      !history_fits(nl.history.rolling.size()) || !history_fits(nl.history.twisting.size()))
    r.fail("contact history does not match the neighbour list");
  const auto tf = r.vec<double>("sim.last_totals.f");
  const auto ti = r.vec<std::int64_t>("sim.last_totals.i");
  if (tf.size() != 3 || ti.size() != 3) r.fail("section 'sim.last_totals' has the wrong size");
  s.last_totals = {tf[0], tf[1], tf[2], static_cast<std::int32_t>(ti[0]), static_cast<std::int32_t>(ti[1]),
                   ti[2]};
  s.potential = r.one<double>("sim.potential");
  s.dissipated = r.one<double>("sim.dissipated");
  if (r.has("sim.retired")) { // absent in checkpoints from before debris retirement: nothing retired
    s.retirement_energy = r.one<double>("sim.retirement_energy");
    s.retired = r.vec<std::uint8_t>("sim.retired");
    if (!s.retired.empty() && s.retired.size() != n) r.fail("retired flags do not match the particles");
    const auto step = r.vec<std::int64_t>("sim.retire_events.step");
    const auto time = r.vec<double>("sim.retire_events.time");
    const auto count = r.vec<std::int32_t>("sim.retire_events.count");
    if (time.size() != step.size() || count.size() != step.size())
      r.fail("retirement events of different lengths");
    for (std::size_t k = 0; k < step.size(); ++k) s.retire_events.push_back({step[k], time[k], count[k]});
  }
  s.max_overlap = r.one<double>("sim.max_overlap");
  s.max_overlap_step = r.one<std::int64_t>("sim.max_overlap_step");
  s.warned_overlap = r.one<std::int64_t>("sim.warned_overlap") != 0;
  const auto warnings = r.one<std::int64_t>("sim.warnings.count");
  for (std::int64_t k = 0; k < warnings; ++k) s.warnings.push_back(r.text(fmt::format("sim.warnings.{}", k)));
  s.step = r.one<std::int64_t>("sim.step");
  s.time = r.one<double>("sim.time");
  SolveLoopState& l = c.loop;
  const auto e0 = r.vec<double>("loop.e0");
  const auto L0 = r.vec<double>("loop.L0");
  if (e0.size() != 5 || L0.size() != 3) r.fail("sections 'loop.e0' / 'loop.L0' have the wrong size");
  l.e0 = {e0[0], e0[1], e0[2], e0[3], e0[4]};
  l.L0 = Vec3(L0[0], L0[1], L0[2]);
  l.e_scale = r.one<double>("loop.e_scale");
  l.l_scale = r.one<double>("loop.l_scale");
  l.recent = r.vec<double>("loop.recent");
  l.next_check = r.one<double>("loop.next_check");
  if (r.has("loop.next_record")) { // checkpoints written before the outcome history have none
    l.history_t = r.vec<double>("loop.history_t");
    l.history_m = r.vec<double>("loop.history_m");
    l.next_record = r.one<double>("loop.next_record");
    if (l.history_t.size() != l.history_m.size())
      r.fail("sections 'loop.history_t' / 'loop.history_m' differ in size");
  }
  l.last_snapshot = r.one<std::int64_t>("loop.last_snapshot");
  l.snapshots_written = r.one<std::int64_t>("loop.snapshots_written");
  l.t_outcome = r.one<double>("loop.t_outcome");
  l.wall_before_s = r.one<double>("loop.wall_before_s");
  l.checkpoints = r.one<std::int64_t>("loop.checkpoints");
  return c;
}

} // namespace rubble
