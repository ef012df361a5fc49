#include "drivers/output_h5.hpp"

#include "sph/material.hpp"
#include "sph/particle_fields.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <utility>

#include "cutcompare_git.hpp"
#include "cutcompare_version.hpp"

namespace cc::drivers {

namespace fs = std::filesystem;

namespace {

std::string h5_message(const H5::Exception& e) {
  std::string m = e.getFuncName();
  if (!m.empty()) m += ": ";
  m += e.getDetailMsg();
  return m;
}

[[noreturn]] void fail_output(const std::string& path, const std::string& why) {
  throw std::runtime_error("output '" + path + "': " + why);
}

// Runs f and turns HDF5 exceptions into std::runtime_error naming the file and the action.
template <class F>
auto guarded(const std::string& path, const char* action, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const H5::Exception& e) {
    fail_output(path, std::string(action) + ": " + h5_message(e));
  }
}

// Every value of a dataset, row-major, converted to T (the HDF5 memory type `type`).
template <class T>
std::vector<T> read_all(H5::H5File& file, const std::string& dataset_path, const H5::PredType& type) {
  H5::DataSet ds = file.openDataSet(dataset_path);
  const hssize_t n = ds.getSpace().getSimpleExtentNpoints();
  std::vector<T> v(static_cast<std::size_t>(n));
  if (n > 0) ds.read(v.data(), type);
  return v;
}

std::string stem_of(const std::string& h5_path) {
  fs::path p(h5_path);
  const std::string ext = p.extension().string();
  if (ext == ".h5" || ext == ".hdf5" || ext == ".hdf") p.replace_extension();
  return p.string();
}

bool path_exists(const std::string& p) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(p, ec));
}

bool is_dir(const std::string& p) {
  std::error_code ec;
  return fs::is_directory(fs::status(p, ec));
}

std::string fmt_g17(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void remove_attr_if_exists(H5::Group& g, const std::string& name) {
  if (g.attrExists(name)) g.removeAttr(name);
}

// String attribute `units` on a dataset (see dataset_units()).
// Group attribute `particle_fields` of a frame: x_m and the names of its XDMF attributes, comma-separated
// (the frame's per-particle datasets, for readers such as validation/h5io.py); rewritten when one is added.
void set_particle_fields(H5::Group& g, const std::vector<XdmfField>& fields) {
  std::string names = "x_m";
  for (const XdmfField& x : fields) names += "," + x.name;
  if (g.attrExists("particle_fields")) g.removeAttr("particle_fields");
  H5::StrType st(H5::PredType::C_S1, names.size());
  g.createAttribute("particle_fields", st, H5::DataSpace(H5S_SCALAR)).write(st, names);
}

void set_units(H5::DataSet& ds, const std::string& units) {
  H5::StrType st(H5::PredType::C_S1, H5T_VARIABLE);
  st.setCset(H5T_CSET_UTF8);
  H5::Attribute a = ds.createAttribute("units", st, H5::DataSpace(H5S_SCALAR));
  a.write(st, units);
}

void write_1d(H5::Group& g, const std::string& name, const double* data, std::size_t n,
              const std::string& units) {
  hsize_t dims[1] = {static_cast<hsize_t>(n)};
  H5::DataSpace sp(1, dims);
  H5::DataSet ds = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, sp);
  if (n > 0) ds.write(data, H5::PredType::NATIVE_DOUBLE);
  set_units(ds, units);
}

void write_2d(H5::Group& g, const std::string& name, const double* data, std::size_t n,
              std::size_t ncomp, const std::string& units) {
  hsize_t dims[2] = {static_cast<hsize_t>(n), static_cast<hsize_t>(ncomp)};
  H5::DataSpace sp(2, dims);
  H5::DataSet ds = g.createDataSet(name, H5::PredType::NATIVE_DOUBLE, sp);
  if (n > 0) ds.write(data, H5::PredType::NATIVE_DOUBLE);
  set_units(ds, units);
}

bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t k = std::strlen(suffix);
  return s.size() > k && s.compare(s.size() - k, k, suffix) == 0;
}

}  // namespace

std::string dataset_units(const std::string& name) {
  // longest suffixes first: "v_m_s" is m/s, not s; "torque_Nm" is N m, not m
  static const std::pair<const char*, const char*> kSuffix[] = {
      {"_m_s", "m/s"}, {"_kg_m3", "kg/m^3"}, {"_Pa", "Pa"}, {"_Nm", "N m"}, {"_N", "N"},
      {"_K", "K"},     {"_W", "W"},          {"_s", "s"},  {"_m", "m"}};
  for (const auto& [suffix, units] : kSuffix)
    if (ends_with(name, suffix)) return units;
  return "1";  // dimensionless: eps_p, damage, body, particle indices
}

namespace {

struct Point2 {
  double x, y;
};

// Twice the signed area of the triangle (o, a, b) [m^2]: > 0 when o, a, b turn counter-clockwise.
double cross2(Point2 o, Point2 a, Point2 b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

[[noreturn]] void fail_polygon(const std::string& why) {
  throw std::invalid_argument("tool outline polygon: " + why);
}

}  // namespace

std::vector<std::array<std::int32_t, 3>> triangulate_polygon(std::span<const double> xy_m) {
  if (xy_m.size() % 2 != 0 || xy_m.size() < 6) {
    fail_polygon(std::to_string(xy_m.size()) + " coordinates; expected x, y pairs of at least 3 vertices");
  }
  const std::size_t k = xy_m.size() / 2;
  if (k > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 2)) {
    fail_polygon(std::to_string(k) + " vertices; at most 2^30 - 1 (int32 indices of the extruded surface)");
  }
  for (std::size_t i = 0; i < xy_m.size(); ++i) {
    if (!std::isfinite(xy_m[i])) fail_polygon("coordinate " + std::to_string(i) + " is not finite");
  }
  const auto pt = [&](std::int32_t i) {
    return Point2{xy_m[2 * static_cast<std::size_t>(i)], xy_m[2 * static_cast<std::size_t>(i) + 1]};
  };
  double twice_area = 0.0;  // shoelace about vertex 0 (no cancellation far from the origin)
  for (std::int32_t i = 1; i + 1 < static_cast<std::int32_t>(k); ++i) twice_area += cross2(pt(0), pt(i), pt(i + 1));
  if (!(twice_area > 0.0)) {
    fail_polygon("signed area " + fmt_g17(0.5 * twice_area) +
                 " m^2; the vertices must run counter-clockwise (area > 0)");
  }
  std::vector<std::int32_t> ring(k);  // the vertices not clipped yet, in polygon order
  for (std::size_t i = 0; i < k; ++i) ring[i] = static_cast<std::int32_t>(i);
  std::vector<std::array<std::int32_t, 3>> tris;
  tris.reserve(k - 2);
  // Ear clipping: vertex b with neighbours a, c is an ear when a, b, c turn counter-clockwise (convex
  // corner) and no other remaining vertex lies in or on the triangle a b c; clipping it leaves a
  // simple polygon. A simple polygon with more than 3 vertices always has an ear.
  while (ring.size() > 3) {
    const std::size_t n = ring.size();
    bool clipped = false;
    for (std::size_t s = 0; s < n && !clipped; ++s) {
      const std::int32_t a = ring[(s + n - 1) % n], b = ring[s], c = ring[(s + 1) % n];
      const Point2 pa = pt(a), pb = pt(b), pc = pt(c);
      if (!(cross2(pa, pb, pc) > 0.0)) continue;  // reflex or collinear corner
      bool empty = true;
      for (std::size_t q = 0; q < n && empty; ++q) {
        const std::int32_t v = ring[q];
        if (v == a || v == b || v == c) continue;
        const Point2 pv = pt(v);
        empty = !(cross2(pa, pb, pv) >= 0.0 && cross2(pb, pc, pv) >= 0.0 && cross2(pc, pa, pv) >= 0.0);
      }
      if (!empty) continue;
      tris.push_back({a, b, c});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(s));
      clipped = true;
    }
    if (clipped) continue;
    // No ear: drop a vertex that is collinear with its neighbours (its triangle has zero area), if any.
    for (std::size_t s = 0; s < n && !clipped; ++s) {
      if (cross2(pt(ring[(s + n - 1) % n]), pt(ring[s]), pt(ring[(s + 1) % n])) == 0.0) {
        ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(s));
        clipped = true;
      }
    }
    if (!clipped) fail_polygon("no ear among " + std::to_string(n) + " remaining vertices: not a simple polygon");
  }
  const double last = cross2(pt(ring[0]), pt(ring[1]), pt(ring[2]));
  if (last > 0.0) {
    tris.push_back({ring[0], ring[1], ring[2]});
  } else if (last < 0.0) {
    fail_polygon("the last triangle turns clockwise: not a simple polygon");
  }
  return tris;
}

ExtrudedSurface extrude_polygon(std::span<const double> xy_m, double half_width_m) {
  if (!(std::isfinite(half_width_m) && half_width_m > 0.0)) {
    throw std::invalid_argument("extrude_polygon: half_width_m = " + fmt_g17(half_width_m) +
                                "; allowed: a finite number > 0 [m]");
  }
  const auto cap = triangulate_polygon(xy_m);  // validates the polygon
  const std::size_t k = xy_m.size() / 2;
  const auto K = static_cast<std::int32_t>(k);
  ExtrudedSurface out;
  out.vertices_m.reserve(6 * k);
  for (const double z : {-half_width_m, half_width_m}) {
    for (std::size_t i = 0; i < k; ++i) {
      out.vertices_m.insert(out.vertices_m.end(), {xy_m[2 * i], xy_m[2 * i + 1], z});
    }
  }
  out.triangles.reserve(3 * (2 * k + 2 * cap.size()));
  for (std::int32_t e = 0; e < K; ++e) {  // side of edge e (vertex e to e + 1): outward normal (dy, -dx, 0)
    const std::int32_t a = e, b = e + 1 == K ? 0 : e + 1;
    out.triangles.insert(out.triangles.end(), {a, b, K + b});
    out.triangles.insert(out.triangles.end(), {a, K + b, K + a});
  }
  for (const auto& t : cap) out.triangles.insert(out.triangles.end(), {K + t[0], K + t[1], K + t[2]});  // +z
  for (const auto& t : cap) out.triangles.insert(out.triangles.end(), {t[0], t[2], t[1]});  // -z: reversed
  return out;
}

// ------------------------------------------------------------------------------------------------
// RunWriter

std::string RunWriter::stem(const std::string& h5_path) { return stem_of(h5_path); }

RunWriter::Paths RunWriter::final_paths(const std::string& h5_path) {
  const std::string stem = stem_of(h5_path);
  return {h5_path, stem + ".xmf", stem + "_force.csv"};
}

RunWriter::Paths RunWriter::staging_paths(const std::string& h5_path) {
  const std::string stem = stem_of(h5_path);
  return {stem + ".partial.h5", stem + ".partial.xmf", stem + ".partial_force.csv"};
}

void RunWriter::check_writable(const std::string& h5_path, bool overwrite) {
  if (h5_path.empty()) fail_output(h5_path, "empty output path");
  const fs::path p(h5_path);
  if (!p.has_filename()) fail_output(h5_path, "the path names a directory, not a file");
  fs::path dir = p.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  const fs::file_status ds = fs::status(dir, ec);
  if (!fs::exists(ds)) fail_output(h5_path, "directory '" + dir.string() + "' does not exist");
  if (!fs::is_directory(ds)) fail_output(h5_path, "'" + dir.string() + "' is not a directory");
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    fail_output(h5_path, "directory '" + dir.string() + "' is not writable (" +
                             std::strerror(errno) + ")");
  }
  const Paths fin = final_paths(h5_path);
  bool any = false;
  for (const std::string* f : {&fin.h5, &fin.xmf, &fin.csv}) {
    if (!path_exists(*f)) continue;
    any = true;
    if (is_dir(*f)) fail_output(h5_path, "'" + *f + "' exists and is a directory");
    if (!overwrite) {
      fail_output(h5_path, "'" + *f +
                               "' already exists; refusing to overwrite it (allow overwriting "
                               "explicitly, e.g. --overwrite, or choose another output path)");
    }
  }
  if (any) {
    const Paths st = staging_paths(h5_path);
    for (const std::string* f : {&st.h5, &st.xmf, &st.csv}) {
      if (is_dir(*f)) fail_output(h5_path, "staging path '" + *f + "' is a directory");
    }
  }
}

RunWriter::RunWriter(const std::string& h5_path, bool overwrite, bool rotational, bool thermal, bool out_of_plane)
    : out_of_plane_(out_of_plane), rotational_(rotational), thermal_(thermal) {
  check_writable(h5_path, overwrite);
  H5::Exception::dontPrint();
  final_ = final_paths(h5_path);
  staged_ = path_exists(final_.h5) || path_exists(final_.xmf) || path_exists(final_.csv);
  current_ = staged_ ? staging_paths(h5_path) : final_;

  force_names_ = {"t_s", "Fc_N", "Ff_N"};
  if (rotational_) {
    force_names_.insert(force_names_.end(), {"Fx_N", "Fy_N", "torque_Nm"});
  }
  if (thermal_) force_names_.insert(force_names_.end(), {"q_tool_W", "T_interface_K", "T_tool_K"});
  if (out_of_plane_) force_names_.push_back("Fz_N");
  force_buf_.assign(force_names_.size(), {});

  guarded(current_.h5, "cannot create HDF5 file", [&] {
    // EXCL for a fresh run: never clobber a file that appeared after the check. TRUNC only for
    // our own staging file.
    file_ = std::make_unique<H5::H5File>(current_.h5, staged_ ? H5F_ACC_TRUNC : H5F_ACC_EXCL);
  });

  csv_ = std::fopen(current_.csv.c_str(), staged_ ? "w" : "wx");
  if (!csv_) {
    const std::string why = std::strerror(errno);
    file_->close();
    file_.reset();
    std::remove(current_.h5.c_str());
    fail_output(current_.csv, "cannot create CSV file (" + why + ")");
  }
  std::string header;
  for (std::size_t i = 0; i < force_names_.size(); ++i) {
    if (i) header += ',';
    header += force_names_[i];
  }
  header += '\n';
  std::fputs(header.c_str(), csv_);

  open_ = true;
  guarded(current_.h5, "cannot initialise HDF5 file", [&] {
    write_root_string("cutcompare_version", CUTCOMPARE_VERSION);
    write_root_string("build_isa", CUTCOMPARE_SOLVER_ISA[0] ? CUTCOMPARE_SOLVER_ISA : "default");
    write_root_string("git_commit", CUTCOMPARE_GIT_COMMIT);
    write_root_string("status", "running");
    write_root_string("body_codes", kBodyCodes);
    H5::Group force = file_->createGroup("/force");
    hsize_t dims[1] = {0};
    hsize_t maxdims[1] = {H5S_UNLIMITED};
    hsize_t chunk[1] = {kForceChunk};
    for (const std::string& n : force_names_) {
      H5::DataSpace sp(1, dims, maxdims);
      H5::DSetCreatPropList pl;
      pl.setChunk(1, chunk);
      H5::DataSet ds = force.createDataSet(n, H5::PredType::NATIVE_DOUBLE, sp, pl);
      set_units(ds, dataset_units(n));
    }
    file_->createGroup("/frames");
  });
  flush();
  rewrite_xdmf();
}

RunWriter::~RunWriter() {
  try {
    if (open_) close("interrupted");
  } catch (...) {
    // A destructor must not throw; the file keeps status "running" in that case.
  }
  if (csv_) std::fclose(csv_);
}

void RunWriter::write_root_string(const std::string& name, const std::string& value) {
  H5::Group root = file_->openGroup("/");
  remove_attr_if_exists(root, name);
  H5::StrType st(H5::PredType::C_S1, H5T_VARIABLE);
  st.setCset(H5T_CSET_UTF8);
  H5::Attribute a = root.createAttribute(name, st, H5::DataSpace(H5S_SCALAR));
  a.write(st, value);
}

void RunWriter::set_attribute(const std::string& name, double value) {
  if (!open_) fail_output(current_.h5, "set_attribute('" + name + "') after close()");
  guarded(current_.h5, "cannot write attribute", [&] {
    H5::Group root = file_->openGroup("/");
    remove_attr_if_exists(root, name);
    H5::Attribute a =
        root.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR));
    a.write(H5::PredType::NATIVE_DOUBLE, &value);
  });
}

void RunWriter::set_attribute(const std::string& name, long value) {
  if (!open_) fail_output(current_.h5, "set_attribute('" + name + "') after close()");
  guarded(current_.h5, "cannot write attribute", [&] {
    H5::Group root = file_->openGroup("/");
    remove_attr_if_exists(root, name);
    const std::int64_t v = value;
    H5::Attribute a =
        root.createAttribute(name, H5::PredType::NATIVE_INT64, H5::DataSpace(H5S_SCALAR));
    a.write(H5::PredType::NATIVE_INT64, &v);
  });
}

void RunWriter::set_attribute(const std::string& name, const std::string& value) {
  if (!open_) fail_output(current_.h5, "set_attribute('" + name + "') after close()");
  guarded(current_.h5, "cannot write attribute", [&] { write_root_string(name, value); });
}

void RunWriter::note_non_finite(std::span<const double> v, const std::string& what, double t_s) {
  if (!non_finite_.empty()) return;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      non_finite_ = what + " (index " + std::to_string(i) + ") at t_s=" + fmt_g17(t_s);
      return;
    }
  }
}

void RunWriter::append_force(double t_s, double Fc_N, double Ff_N, double Fx_N, double Fy_N,
                             double torque_Nm, const ThermalSample& heat, double Fz_N) {
  if (!open_) fail_output(current_.h5, "append_force() after close()");
  // the values in the order of force_names_: t, Fc, Ff, [Fx, Fy, torque], [q_tool, T_interface, T_tool], [Fz]
  double all[10];
  std::size_t m = 0;
  for (double v : {t_s, Fc_N, Ff_N}) all[m++] = v;
  if (rotational_)
    for (double v : {Fx_N, Fy_N, torque_Nm}) all[m++] = v;
  if (thermal_)
    for (double v : {heat.q_tool_W, heat.T_interface_K, heat.T_tool_K}) all[m++] = v;
  if (out_of_plane_) all[m++] = Fz_N;
  for (std::size_t i = 0; i < force_names_.size(); ++i) {
    force_buf_[i].push_back(all[i]);
    // T_interface_K is NaN while no workpiece particle touches the tool (documented), not a blow-up
    if (non_finite_.empty() && !std::isfinite(all[i]) && force_names_[i] != "T_interface_K") {
      non_finite_ = "/force/" + force_names_[i] + " (sample " +
                    std::to_string(n_force_samples() - 1) + ") at t_s=" + fmt_g17(t_s);
    }
  }
  if (force_buf_.front().size() >= kAutoFlushSamples) flush();
}

void RunWriter::flush() {
  if (!open_) return;
  const std::size_t k = force_buf_.front().size();
  if (k > 0) {
    guarded(current_.h5, "cannot append force samples", [&] {
      const hsize_t n_old = n_force_written_;
      const hsize_t n_new = n_old + k;
      const hsize_t count[1] = {k};
      const hsize_t offset[1] = {n_old};
      for (std::size_t i = 0; i < force_names_.size(); ++i) {
        H5::DataSet ds = file_->openDataSet("/force/" + force_names_[i]);
        ds.extend(&n_new);
        H5::DataSpace fsp = ds.getSpace();
        fsp.selectHyperslab(H5S_SELECT_SET, count, offset);
        H5::DataSpace msp(1, count);
        ds.write(force_buf_[i].data(), H5::PredType::NATIVE_DOUBLE, msp, fsp);
      }
    });
    std::string rows;
    char buf[64];
    for (std::size_t j = 0; j < k; ++j) {
      for (std::size_t i = 0; i < force_names_.size(); ++i) {
        std::snprintf(buf, sizeof buf, i ? ",%.17g" : "%.17g", force_buf_[i][j]);
        rows += buf;
      }
      rows += '\n';
    }
    if (std::fputs(rows.c_str(), csv_) < 0) {
      fail_output(current_.csv, std::string("cannot write CSV rows (") + std::strerror(errno) + ")");
    }
    n_force_written_ += k;
    for (auto& b : force_buf_) b.clear();
  }
  if (std::fflush(csv_) != 0) {
    fail_output(current_.csv, std::string("cannot flush CSV (") + std::strerror(errno) + ")");
  }
  guarded(current_.h5, "cannot flush HDF5 file", [&] { file_->flush(H5F_SCOPE_GLOBAL); });
}

std::size_t RunWriter::write_frame(double t_s, const cc::sph::Particles& P,
                                   std::span<const double> tool_outline_m, double tool_half_width_m) {
  if (!open_) fail_output(current_.h5, "write_frame() after close()");
  const std::size_t n = P.size();
  const auto check_size = [&](std::size_t s, const char* what) {
    if (s != n) {
      fail_output(current_.h5, std::string("write_frame: particle array '") + what + "' has " +
                                   std::to_string(s) + " entries, expected " + std::to_string(n));
    }
  };
  check_size(P.y.size(), "y");
  check_size(P.vx.size(), "vx");
  check_size(P.vy.size(), "vy");
  for (const cc::sph::ParticleField& f : cc::sph::kParticleFields)  // optional fields: empty or full
    if (f.frame_name && !(f.optional && (P.*f.member).empty())) check_size((P.*f.member).size(), f.name);
  check_size(P.sxx.size(), "sxx");
  check_size(P.syy.size(), "syy");
  check_size(P.szz.size(), "szz");
  check_size(P.sxy.size(), "sxy");
  check_size(P.body.size(), "body");
  const bool three_d = !P.z.empty();  // a 3-D particle set (sph/particles.hpp): z, vz, sxz, syz sized
  if (three_d) {
    check_size(P.z.size(), "z");
    check_size(P.vz.size(), "vz");
    check_size(P.sxz.size(), "sxz");
    check_size(P.syz.size(), "syz");
  }
  const int dim = three_d ? 3 : 2;
  if (dimension_ != 0 && dim != dimension_) {
    fail_output(current_.h5, "write_frame: the particles are " + std::to_string(dim) +
                                 "-D, the file's earlier frames " + std::to_string(dimension_) +
                                 "-D (root attribute dimension); one run has one dimension");
  }
  if (tool_outline_m.size() % 2 != 0 || (!tool_outline_m.empty() && tool_outline_m.size() < 6)) {
    fail_output(current_.h5, "write_frame: the tool outline has " +
                                 std::to_string(tool_outline_m.size()) +
                                 " coordinates; expected x, y pairs of at least 3 vertices");
  }
  if (!(std::isfinite(tool_half_width_m) && tool_half_width_m >= 0.0)) {
    fail_output(current_.h5, "write_frame: tool_half_width_m = " + fmt_g17(tool_half_width_m) +
                                 "; allowed: 0 (no extrusion) or a finite number > 0 [m]");
  }
  if (tool_half_width_m > 0.0 && (!three_d || tool_outline_m.empty())) {
    fail_output(current_.h5, std::string("write_frame: tool_half_width_m > 0 extrudes the tool outline in z, "
                                         "which needs ") +
                                 (three_d ? "a tool outline (none given)" : "3-D particles (these are 2-D)"));
  }
  // 3D tool: the outline extruded over z in [-w, w]. A non-finite outline (written as it is and
  // recorded, see NON-FINITE DATA) cannot be triangulated: that frame keeps the outline only.
  ExtrudedSurface tool_surface;
  const bool outline_finite = std::all_of(tool_outline_m.begin(), tool_outline_m.end(),
                                          [](double v) { return std::isfinite(v); });
  if (tool_half_width_m > 0.0 && outline_finite) {
    try {
      tool_surface = extrude_polygon(tool_outline_m, tool_half_width_m);
    } catch (const std::invalid_argument& e) {
      fail_output(current_.h5, std::string("write_frame: ") + e.what());
    }
  }
  if (n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    fail_output(current_.h5, "write_frame: more than 2^31 - 1 particles (XDMF int32 connectivity)");
  }
  const std::size_t k_tool = tool_outline_m.size() / 2;
  const std::string ids = "/xdmf/particle_index_" + std::to_string(n);

  const std::size_t index = frames_.size();
  char name[32];
  std::snprintf(name, sizeof name, "%04zu", index);
  const std::string group = std::string("/frames/") + name;

  // XDMF attributes of the frame: the derived fields, then the table's, then body (filled below);
  // 3D: v_m_s is itself N x 3, and the 6-component deviatoric stress follows body
  std::vector<XdmfField> fields = {{"v_m_s", 3, "Float", 8, three_d ? "" : "v_xyz_m_s"},
                                   {"von_mises_Pa", 1, "Float", 8, ""}};
  guarded(current_.h5, "cannot write frame", [&] {
    if (dimension_ == 0) {  // root attribute "dimension", int64 like set_attribute(long)
      H5::Group root = file_->openGroup("/");
      remove_attr_if_exists(root, "dimension");
      const std::int64_t d = dim;
      root.createAttribute("dimension", H5::PredType::NATIVE_INT64, H5::DataSpace(H5S_SCALAR))
          .write(H5::PredType::NATIVE_INT64, &d);
    }
    H5::Group g = file_->createGroup(group);
    H5::Attribute a = g.createAttribute("t_s", H5::PredType::NATIVE_DOUBLE,
                                        H5::DataSpace(H5S_SCALAR));
    a.write(H5::PredType::NATIVE_DOUBLE, &t_s);

    if (three_d) {
      write_frame_3d(g, group, t_s, P);
    } else {
      write_frame_2d(g, group, t_s, P);
    }
    // the fields of the particle-field table with a frame name (sph/particle_fields.hpp), as they are;
    // optional ones (T_K, damage) only when the material model has them
    for (const cc::sph::ParticleField& f : cc::sph::kParticleFields) {
      const cc::sph::Field& v = P.*f.member;
      if (!f.frame_name || v.empty()) continue;
      note_non_finite(v, group + "/" + f.frame_name, t_s);
      write_1d(g, f.frame_name, v.data(), n, f.unit);
      fields.push_back({f.frame_name, 1, "Float", 8, ""});
    }
    fields.push_back({"body", 1, "UChar", 1, ""});
    if (three_d) fields.push_back({"stress_dev_Pa", 6, "Float", 8, ""});
    set_particle_fields(g, fields);

    hsize_t dims[1] = {static_cast<hsize_t>(n)};
    H5::DataSet b = g.createDataSet("body", H5::PredType::NATIVE_UINT8, H5::DataSpace(1, dims));
    if (n > 0) b.write(P.body.data(), H5::PredType::NATIVE_UINT8);
    set_units(b, "1");

    if (k_tool > 0) {
      note_non_finite(tool_outline_m, group + "/tool_outline_m", t_s);
      write_2d(g, "tool_outline_m", tool_outline_m.data(), k_tool, 2, "m");
    }
    if (!tool_surface.triangles.empty()) {
      write_2d(g, "tool_surface_m", tool_surface.vertices_m.data(), 2 * k_tool, 3, "m");
      H5::DataSet ds = g.openDataSet("tool_surface_m");
      ds.createAttribute("half_width_m", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR))
          .write(H5::PredType::NATIVE_DOUBLE, &tool_half_width_m);
      hsize_t d2[2] = {static_cast<hsize_t>(tool_surface.triangles.size() / 3), 3};
      H5::DataSet tri = g.createDataSet("tool_triangles", H5::PredType::NATIVE_INT32, H5::DataSpace(2, d2));
      tri.write(tool_surface.triangles.data(), H5::PredType::NATIVE_INT32);
      set_units(tri, "1");
    }
    // XDMF connectivity 0 ... n-1 of the particle grid, one per particle count (written once)
    if (!file_->nameExists("/xdmf")) file_->createGroup("/xdmf");
    if (!file_->nameExists(ids)) {
      std::vector<std::int32_t> idx(n);
      for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<std::int32_t>(i);
      hsize_t d1[1] = {static_cast<hsize_t>(n)};
      H5::DataSet c = file_->createDataSet(ids, H5::PredType::NATIVE_INT32, H5::DataSpace(1, d1));
      if (n > 0) c.write(idx.data(), H5::PredType::NATIVE_INT32);
      set_units(c, "1");
    }
  });

  XdmfFrame f;
  f.group = group;
  f.t_s = t_s;
  f.n_points = n;
  f.connectivity_dataset = ids;
  f.dimension = dim;
  f.n_tool_vertices = k_tool;
  if (!tool_surface.triangles.empty()) {
    f.n_tool_vertices = 2 * k_tool;
    f.tool_dataset = "tool_surface_m";
    f.n_tool_triangles = tool_surface.triangles.size() / 3;
  }
  f.fields = std::move(fields);
  frames_.push_back(std::move(f));
  dimension_ = dim;
  flush();
  rewrite_xdmf();
  return index;
}

// scratch_ = the columns cols side by side, n rows (row i: cols[0][i], cols[1][i], ...); a nullptr column is 0.
void RunWriter::interleave(std::size_t n, std::initializer_list<const double*> cols) {
  const std::size_t k = cols.size();
  scratch_.resize(k * n);
  std::size_t c = 0;
  for (const double* col : cols) {
    for (std::size_t i = 0; i < n; ++i) scratch_[k * i + c] = col ? col[i] : 0.0;
    ++c;
  }
}

void RunWriter::write_frame_2d(H5::Group& g, const std::string& group, double t_s,
                               const cc::sph::Particles& P) {
  const std::size_t n = P.size();
  interleave(n, {P.x.data(), P.y.data()});
  note_non_finite(scratch_, group + "/x_m", t_s);
  write_2d(g, "x_m", scratch_.data(), n, 2, "m");
  interleave(n, {P.vx.data(), P.vy.data()});
  note_non_finite(scratch_, group + "/v_m_s", t_s);
  write_2d(g, "v_m_s", scratch_.data(), n, 2, "m/s");
  interleave(n, {P.vx.data(), P.vy.data(), nullptr});  // the same velocity with vz = 0, for the XDMF vector (xdmf.hpp)
  write_2d(g, "v_xyz_m_s", scratch_.data(), n, 3, "m/s");

  scratch_.resize(n);
  for (std::size_t i = 0; i < n; ++i) scratch_[i] = cc::sph::von_mises(P.sxx[i], P.syy[i], P.sxy[i], P.szz[i]);
  note_non_finite(scratch_, group + "/von_mises_Pa", t_s);
  write_1d(g, "von_mises_Pa", scratch_.data(), n, "Pa");
}

void RunWriter::write_frame_3d(H5::Group& g, const std::string& group, double t_s,
                               const cc::sph::Particles& P) {
  const std::size_t n = P.size();
  interleave(n, {P.x.data(), P.y.data(), P.z.data()});
  note_non_finite(scratch_, group + "/x_m", t_s);
  write_2d(g, "x_m", scratch_.data(), n, 3, "m");
  interleave(n, {P.vx.data(), P.vy.data(), P.vz.data()});
  note_non_finite(scratch_, group + "/v_m_s", t_s);
  write_2d(g, "v_m_s", scratch_.data(), n, 3, "m/s");

  // the deviatoric stress, columns in kStressDevComponents order: xx, yy, zz, xy, yz, xz
  interleave(n, {P.sxx.data(), P.syy.data(), P.szz.data(), P.sxy.data(), P.syz.data(), P.sxz.data()});
  note_non_finite(scratch_, group + "/stress_dev_Pa", t_s);
  write_2d(g, "stress_dev_Pa", scratch_.data(), n, 6, "Pa");
  {
    H5::DataSet ds = g.openDataSet("stress_dev_Pa");
    const std::string order = kStressDevComponents;
    H5::StrType st(H5::PredType::C_S1, H5T_VARIABLE);
    st.setCset(H5T_CSET_UTF8);
    ds.createAttribute("components", st, H5::DataSpace(H5S_SCALAR)).write(st, order);
  }

  scratch_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    scratch_[i] = cc::sph::von_mises<3>(
        cc::sph::Deviator<3>{P.sxx[i], P.syy[i], P.szz[i], P.sxy[i], P.sxz[i], P.syz[i]});
  note_non_finite(scratch_, group + "/von_mises_Pa", t_s);
  write_1d(g, "von_mises_Pa", scratch_.data(), n, "Pa");
}

void RunWriter::add_frame_dataset(const std::string& name, std::span<const double> values,
                                  std::size_t components, const std::string& units) {
  if (!open_) fail_output(current_.h5, "add_frame_dataset() after close()");
  if (frames_.empty()) fail_output(current_.h5, "add_frame_dataset('" + name + "') before any frame");
  if (components == 0) fail_output(current_.h5, "add_frame_dataset('" + name + "'): 0 components");
  XdmfFrame& f = frames_.back();
  if (values.size() != f.n_points * components) {
    fail_output(current_.h5, "add_frame_dataset('" + name + "'): " +
                                 std::to_string(values.size()) + " values, expected " +
                                 std::to_string(f.n_points) + " x " + std::to_string(components));
  }
  if (name.empty() || name.find('/') != std::string::npos || name == f.geometry_dataset ||
      std::any_of(f.fields.begin(), f.fields.end(),
                  [&](const XdmfField& x) { return x.name == name; })) {
    fail_output(current_.h5, "add_frame_dataset: invalid or duplicate name '" + name + "' in " +
                                 f.group);
  }
  const std::string u = units.empty() ? dataset_units(name) : units;
  guarded(current_.h5, "cannot write frame dataset", [&] {
    H5::Group g = file_->openGroup(f.group);
    if (components == 1) {
      write_1d(g, name, values.data(), f.n_points, u);
    } else {
      write_2d(g, name, values.data(), f.n_points, components, u);
    }
  });
  note_non_finite(values, f.group + "/" + name, f.t_s);
  f.fields.push_back({name, components, "Float", 8, ""});
  guarded(current_.h5, "cannot write frame dataset", [&] {
    H5::Group g = file_->openGroup(f.group);
    set_particle_fields(g, f.fields);
  });
  flush();
  rewrite_xdmf();
}

void RunWriter::rewrite_xdmf() {
  write_text_file_atomic(current_.xmf,
                         xdmf_document(fs::path(current_.h5).filename().string(), frames_));
}

std::string RunWriter::close(const std::string& status) {
  if (!open_) return stored_status_;
  std::string st = status;
  if (st == "completed" && !non_finite_.empty()) {
    st = "unstable: non-finite value in " + non_finite_;
  }
  flush();
  guarded(current_.h5, "cannot close HDF5 file", [&] {
    write_root_string("status", st);
    file_->flush(H5F_SCOPE_GLOBAL);
    file_->close();
  });
  file_.reset();
  const int rc = std::fclose(csv_);
  csv_ = nullptr;
  open_ = false;
  stored_status_ = st;
  if (rc != 0) fail_output(current_.csv, std::string("cannot close CSV (") + std::strerror(errno) + ")");

  if (staged_ && st == "completed") {
    const Paths staged = current_;
    std::error_code ec;
    fs::rename(staged.h5, final_.h5, ec);
    if (ec) fail_output(final_.h5, "cannot move '" + staged.h5 + "' into place: " + ec.message());
    fs::rename(staged.csv, final_.csv, ec);
    if (ec) fail_output(final_.csv, "cannot move '" + staged.csv + "' into place: " + ec.message());
    current_ = final_;
    rewrite_xdmf();
    fs::remove(staged.xmf, ec);
  }
  return st;
}

// ------------------------------------------------------------------------------------------------
// RunReader

RunReader::RunReader(const std::string& h5_path) : path_(h5_path) {
  H5::Exception::dontPrint();
  guarded(path_, "cannot open HDF5 file", [&] {
    file_ = std::make_unique<H5::H5File>(path_, H5F_ACC_RDONLY);
  });
}

bool RunReader::has_attribute(const std::string& name) const {
  return guarded(path_, "attribute lookup", [&] { return file_->openGroup("/").attrExists(name); });
}

std::vector<std::string> RunReader::attribute_names() const {
  return guarded(path_, "attribute list", [&] {
    H5::Group root = file_->openGroup("/");
    std::vector<std::string> names;
    const int n = root.getNumAttrs();
    for (int i = 0; i < n; ++i) names.push_back(root.openAttribute(static_cast<unsigned>(i)).getName());
    std::sort(names.begin(), names.end());
    return names;
  });
}

double RunReader::attribute_double(const std::string& name) const {
  return guarded(path_, ("attribute '" + name + "'").c_str(), [&] {
    double v = 0.0;
    file_->openGroup("/").openAttribute(name).read(H5::PredType::NATIVE_DOUBLE, &v);
    return v;
  });
}

long RunReader::attribute_long(const std::string& name) const {
  return guarded(path_, ("attribute '" + name + "'").c_str(), [&] {
    std::int64_t v = 0;
    file_->openGroup("/").openAttribute(name).read(H5::PredType::NATIVE_INT64, &v);
    return static_cast<long>(v);
  });
}

std::string RunReader::attribute_string(const std::string& name) const {
  return guarded(path_, ("attribute '" + name + "'").c_str(), [&] {
    H5::Attribute a = file_->openGroup("/").openAttribute(name);
    std::string s;
    a.read(a.getDataType(), s);
    return s;
  });
}

double RunReader::object_attribute_double(const std::string& object_path,
                                          const std::string& name) const {
  double v = 0.0;
  const hid_t a = H5Aopen_by_name(file_->getId(), object_path.c_str(), name.c_str(), H5P_DEFAULT,
                                  H5P_DEFAULT);
  if (a < 0) fail_output(path_, "no attribute '" + name + "' on '" + object_path + "'");
  const herr_t rc = H5Aread(a, H5T_NATIVE_DOUBLE, &v);
  H5Aclose(a);
  if (rc < 0) fail_output(path_, "cannot read attribute '" + name + "' on '" + object_path + "'");
  return v;
}

std::string RunReader::object_attribute_string(const std::string& object_path,
                                              const std::string& name) const {
  return guarded(path_, ("attribute '" + name + "' of '" + object_path + "'").c_str(), [&] {
    H5::Attribute a = file_->openDataSet(object_path).openAttribute(name);
    std::string s;
    a.read(a.getDataType(), s);
    return s;
  });
}

std::vector<std::int32_t> RunReader::read_i32(const std::string& dataset_path) const {
  return guarded(path_, ("dataset '" + dataset_path + "'").c_str(),
                 [&] { return read_all<std::int32_t>(*file_, dataset_path, H5::PredType::NATIVE_INT32); });
}

bool RunReader::exists(const std::string& path) const {
  if (path.empty() || path[0] != '/') return false;
  if (path == "/") return true;
  std::size_t pos = 1;
  while (true) {
    const std::size_t next = path.find('/', pos);
    const std::string prefix = path.substr(0, next);
    if (H5Lexists(file_->getId(), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (next == std::string::npos) return true;
    pos = next + 1;
  }
}

std::vector<unsigned long long> RunReader::shape(const std::string& dataset_path) const {
  return guarded(path_, ("dataset '" + dataset_path + "'").c_str(), [&] {
    H5::DataSpace sp = file_->openDataSet(dataset_path).getSpace();
    const int r = sp.getSimpleExtentNdims();
    std::vector<hsize_t> d(static_cast<std::size_t>(r));
    if (r > 0) sp.getSimpleExtentDims(d.data());
    return std::vector<unsigned long long>(d.begin(), d.end());
  });
}

std::vector<unsigned long long> RunReader::max_shape(const std::string& dataset_path) const {
  return guarded(path_, ("dataset '" + dataset_path + "'").c_str(), [&] {
    H5::DataSpace sp = file_->openDataSet(dataset_path).getSpace();
    const int r = sp.getSimpleExtentNdims();
    std::vector<hsize_t> d(static_cast<std::size_t>(r)), m(static_cast<std::size_t>(r));
    if (r > 0) sp.getSimpleExtentDims(d.data(), m.data());
    return std::vector<unsigned long long>(m.begin(), m.end());
  });
}

bool RunReader::chunked(const std::string& dataset_path) const {
  return guarded(path_, ("dataset '" + dataset_path + "'").c_str(), [&] {
    return file_->openDataSet(dataset_path).getCreatePlist().getLayout() == H5D_CHUNKED;
  });
}

std::vector<double> RunReader::read_doubles(const std::string& dataset_path) const {
  return guarded(path_, ("dataset '" + dataset_path + "'").c_str(),
                 [&] { return read_all<double>(*file_, dataset_path, H5::PredType::NATIVE_DOUBLE); });
}

std::vector<std::uint8_t> RunReader::read_u8(const std::string& dataset_path) const {
  return guarded(path_, ("dataset '" + dataset_path + "'").c_str(),
                 [&] { return read_all<std::uint8_t>(*file_, dataset_path, H5::PredType::NATIVE_UINT8); });
}

std::vector<std::string> RunReader::frame_groups() const {
  return guarded(path_, "group '/frames'", [&] {
    H5::Group g = file_->openGroup("/frames");
    std::vector<std::string> names;
    const hsize_t n = g.getNumObjs();
    for (hsize_t i = 0; i < n; ++i) names.push_back(g.getObjnameByIdx(i));
    std::sort(names.begin(), names.end());
    return names;
  });
}

}  // namespace cc::drivers
