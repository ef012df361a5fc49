#include "drivers/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <stdexcept>

#include "cutcompare_version.hpp"
#include "drivers/output_h5.hpp"

namespace cc::drivers {

namespace {

constexpr char kMagic[] = "CUTCOMPARE-RESTART\n";  // 19 bytes + format + byte-order mark
constexpr std::uint32_t kByteOrderMark = 0x01020304u;

std::uint64_t fnv1a(const char* data, std::size_t n) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ull;
  }
  return h;
}

class Out {
 public:
  template <class T> void pod(const T& v) { buf.append(reinterpret_cast<const char*>(&v), sizeof(T)); }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    buf.append(s);
  }
  template <class T> void vec(const std::vector<T>& v) {
    pod<std::uint64_t>(v.size());
    buf.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void named(const std::vector<std::pair<std::string, std::vector<double>>>& a) {
    pod<std::uint64_t>(a.size());
    for (const auto& [name, v] : a) {
      str(name);
      vec(v);
    }
  }
  std::string buf;
};

class In {
 public:
  In(const std::string& b, std::size_t end, std::string path) : buf_(b), end_(end), path_(std::move(path)) {}
  template <class T> T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, buf_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    need(n);
    std::string s = buf_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  template <class T> std::vector<T> vec() {
    const auto n = pod<std::uint64_t>();
    if (n > (end_ - pos_) / sizeof(T)) corrupt();
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), buf_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  std::vector<std::pair<std::string, std::vector<double>>> named() {
    const auto n = pod<std::uint64_t>();
    if (n > 10000) corrupt();
    std::vector<std::pair<std::string, std::vector<double>>> a;
    for (std::uint64_t k = 0; k < n; ++k) {
      std::string name = str();
      a.emplace_back(std::move(name), vec<double>());
    }
    return a;
  }
  bool at_end() const { return pos_ == end_; }
  [[noreturn]] void corrupt() const {
    throw std::invalid_argument("restart file '" + path_ + "' is truncated or corrupt");
  }

 private:
  void need(std::uint64_t n) const {
    if (n > end_ - pos_) corrupt();
  }
  const std::string& buf_;
  std::size_t pos_ = 0, end_;
  std::string path_;
};

// Options that may differ between the interrupted run and its continuation: where and how the
// output goes, the thread count (results do not depend on it), the snapshot count and guards.
const std::set<std::string>& restart_free_keys() {
  static const std::set<std::string> k = {"out", "overwrite", "threads", "thread-policy", "quiet", "frames",
                                          "max-particles", "checkpoint-every-ms", "tool", "cf"};
  return k;
}

[[noreturn]] void io_error(const std::string& path, const std::string& what) {
  throw std::runtime_error("restart file '" + path + "': " + what + ": " + std::strerror(errno));
}

}  // namespace

std::string checkpoint_path(const std::string& h5_path) { return RunWriter::stem(h5_path) + ".restart"; }

std::string run_fingerprint(const Options& o, const PlannedRun& run) {
  std::istringstream in(options_to_toml(o));
  std::ostringstream out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const auto eq = line.find(" = ");
    if (eq == std::string::npos) continue;
    if (restart_free_keys().count(line.substr(0, eq))) continue;
    out << line << "\n";
  }
  out << "run tool = " << run.model->name << "\n";
  if (run.model->uses_cf) out << "run cf = " << format_cf(run.cf) << "\n";
  return out.str();
}

void write_checkpoint(const std::string& path, const RunCheckpoint& c) {
  Out o;
  o.buf.append(kMagic, sizeof(kMagic) - 1);
  o.pod(kCheckpointFormat);
  o.pod(kByteOrderMark);
  o.str(c.version);
  o.str(c.fingerprint);
  o.pod(c.solver.t);
  o.pod(c.solver.dt);
  o.pod(c.solver.supp_x);
  o.pod(c.solver.supp_y);
  o.pod<std::int64_t>(c.solver.step);
  const auto& b = c.solver.budgets;
  for (double v : {b.kinetic, b.internal, b.interface, b.tool_work, b.energy0, b.px, b.py, b.px0,
                   b.py0, b.impulse_x, b.impulse_y, b.heat_content, b.heat_content0, b.heat_plastic,
                   b.heat_from_tools, b.heat_friction, b.heat_into_tools})
    o.pod(v);
  o.named(c.solver_arrays);
  o.vec(c.body);
  o.named(c.tool_arrays);
  for (double v : {c.loop.acc.fc, c.loop.acc.ff, c.loop.acc.fx, c.loop.acc.fy, c.loop.acc.mz, c.loop.acc.fz}) o.pod(v);
  o.pod<std::int64_t>(c.loop.acc.n);
  for (double v : {c.loop.next_sample_s, c.loop.next_checkpoint_s, c.loop.max_penetration_m, c.loop.wall_s, c.loop.loop_s}) o.pod(v);
  const ForceSeries& f = c.loop.series;
  for (const auto* v : {&f.t_s, &f.Fc_N, &f.Ff_N, &f.Fx_N, &f.Fy_N, &f.torque_Nm, &f.depth_of_cut_m, &f.q_tool_W,
                        &f.T_interface_K, &f.T_tool_K, &f.Fz_N})
    o.vec(*v);
  o.pod(fnv1a(o.buf.data(), o.buf.size()));

  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) io_error(tmp, "cannot create");
  std::size_t done = 0;
  while (done < o.buf.size()) {
    const ssize_t w = ::write(fd, o.buf.data() + done, o.buf.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      errno = e;
      io_error(tmp, "write failed");
    }
    done += static_cast<std::size_t>(w);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    errno = e;
    io_error(tmp, "fsync/close failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    errno = e;
    io_error(path, "rename failed");
  }
}

RunCheckpoint read_checkpoint(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::invalid_argument("--restart '" + path + "': no such file (or not a regular file)");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::invalid_argument("--restart '" + path + "': cannot be read");
  const std::string buf((std::istreambuf_iterator<char>(f)), {});
  const std::size_t head = sizeof(kMagic) - 1;
  if (buf.size() < head + 8 || buf.compare(0, head, kMagic) != 0)
    throw std::invalid_argument("--restart '" + path + "' is not a cutcompare restart file");
  In in(buf, buf.size(), path);
  for (std::size_t k = 0; k < head; ++k) in.pod<char>();
  const auto format = in.pod<std::uint32_t>();
  const auto bom = in.pod<std::uint32_t>();
  if (bom != kByteOrderMark)
    throw std::invalid_argument("--restart '" + path + "' was written on a machine of another byte order");
  if (format != kCheckpointFormat)
    throw std::invalid_argument("--restart '" + path + "' has restart format " + std::to_string(format) +
                                "; this cutcompare reads format " + std::to_string(kCheckpointFormat));
  if (buf.size() < head + 16) in.corrupt();
  std::uint64_t sum;
  std::memcpy(&sum, buf.data() + buf.size() - 8, 8);
  if (sum != fnv1a(buf.data(), buf.size() - 8)) in.corrupt();

  In body(buf, buf.size() - 8, path);
  for (std::size_t k = 0; k < head + 8; ++k) body.pod<char>();
  RunCheckpoint c;
  c.version = body.str();
  c.fingerprint = body.str();
  c.solver.t = body.pod<double>();
  c.solver.dt = body.pod<double>();
  c.solver.supp_x = body.pod<double>();
  c.solver.supp_y = body.pod<double>();
  c.solver.step = static_cast<long>(body.pod<std::int64_t>());
  auto& b = c.solver.budgets;
  for (double* v : {&b.kinetic, &b.internal, &b.interface, &b.tool_work, &b.energy0, &b.px, &b.py,
                    &b.px0, &b.py0, &b.impulse_x, &b.impulse_y, &b.heat_content, &b.heat_content0,
                    &b.heat_plastic, &b.heat_from_tools, &b.heat_friction, &b.heat_into_tools})
    *v = body.pod<double>();
  c.solver_arrays = body.named();
  c.body = body.vec<std::uint8_t>();
  c.tool_arrays = body.named();
  for (double* v : {&c.loop.acc.fc, &c.loop.acc.ff, &c.loop.acc.fx, &c.loop.acc.fy, &c.loop.acc.mz, &c.loop.acc.fz})
    *v = body.pod<double>();
  c.loop.acc.n = static_cast<long>(body.pod<std::int64_t>());
  for (double* v : {&c.loop.next_sample_s, &c.loop.next_checkpoint_s, &c.loop.max_penetration_m, &c.loop.wall_s,
                    &c.loop.loop_s})
    *v = body.pod<double>();
  ForceSeries& s = c.loop.series;
  for (auto* v : {&s.t_s, &s.Fc_N, &s.Ff_N, &s.Fx_N, &s.Fy_N, &s.torque_Nm, &s.depth_of_cut_m, &s.q_tool_W,
                  &s.T_interface_K, &s.T_tool_K, &s.Fz_N})
    *v = body.vec<double>();
  if (!body.at_end()) body.corrupt();
  return c;
}

void check_compatible(const RunCheckpoint& c, const std::string& path, const std::string& fingerprint) {
  if (c.version != CUTCOMPARE_VERSION)
    throw std::invalid_argument("--restart '" + path + "' was written by cutcompare " + c.version +
                                "; this is cutcompare " CUTCOMPARE_VERSION
                                " (a restart file is read only by the version that wrote it)");
  if (c.fingerprint == fingerprint) return;
  std::istringstream a(c.fingerprint), b(fingerprint);
  std::string la, lb;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(a, la)), gb = static_cast<bool>(std::getline(b, lb));
    if (!ga && !gb) break;
    if (ga && gb && la == lb) continue;
    throw std::invalid_argument("--restart '" + path + "' belongs to another run: it has '" +
                                (ga ? la : std::string("(nothing)")) + "', this run has '" +
                                (gb ? lb : std::string("(nothing)")) +
                                "'; give the same scene, tool and solver options as the run that wrote it");
  }
}

void capture_state(RunCheckpoint& c, cc::sph::Solver& solver, const cc::sph::Tool& tool) {
  c.version = CUTCOMPARE_VERSION;
  c.solver = solver.scalars();
  c.solver_arrays.clear();
  for (const auto& [name, v] : solver.state_arrays()) c.solver_arrays.emplace_back(name, std::vector<double>(v->begin(), v->end()));
  c.body = solver.particles().body;
  c.tool_arrays = tool.save_state();
}

void restore_state(const RunCheckpoint& c, const std::string& path, cc::sph::Solver& solver,
                   cc::sph::Tool& tool) {
  const auto bad = [&](const std::string& what) {
    throw std::invalid_argument("--restart '" + path + "' does not fit this scene: " + what);
  };
  const auto& p = solver.particles();
  if (c.body.size() != p.size())
    bad(std::to_string(c.body.size()) + " particles in the file, " + std::to_string(p.size()) + " in the scene");
  if (c.body != p.body) bad("the particle kinds (workpiece/fixed/tool) differ");
  auto arrays = solver.state_arrays();
  if (arrays.size() != c.solver_arrays.size()) bad("another set of solver arrays");
  for (std::size_t k = 0; k < arrays.size(); ++k) {
    const auto& [name, v] = c.solver_arrays[k];
    if (name != arrays[k].first) bad("solver array '" + name + "' where '" + arrays[k].first + "' was expected");
    if (v.size() != arrays[k].second->size())
      bad("solver array '" + name + "' has " + std::to_string(v.size()) + " values, expected " +
          std::to_string(arrays[k].second->size()));
  }
  try {
    tool.load_state(c.tool_arrays, p.size());
  } catch (const std::invalid_argument& e) {
    bad(e.what());
  }
  for (std::size_t k = 0; k < arrays.size(); ++k)
    arrays[k].second->assign(c.solver_arrays[k].second.begin(), c.solver_arrays[k].second.end());
  solver.restore_scalars(c.solver);
}

}  // namespace cc::drivers
