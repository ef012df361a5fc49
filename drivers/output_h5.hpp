#pragma once
// Run output: one HDF5 file per run, an XDMF companion for ParaView and a CSV of the force series.
//
// FILE CONTRACT (public; names are fixed, change them only on purpose with docs/output.md and tests)
//   <stem>.h5
//     root attributes   cutcompare_version, build_isa, git_commit, body_codes (kBodyCodes), status ("running" while the run is going, then
//                       "completed", "interrupted" or "unstable: <reason>"), dimension (int64 2 or 3,
//                       written with the first frame: 3 when the particles are 3D), and everything the
//                       driver sets with set_attribute(): scene, tool, cf (FE only), resolution, dx_m,
//                       h_m, dt_s, n_particles, n_tool_particles | n_tool_segments, n_steps, wall_s,
//                       particle_steps_per_s, command_line, every scene parameter (unit in its name).
//     /force/t_s, /force/Fc_N, /force/Ff_N            1-D double, chunked, unlimited max size
//     /force/Fx_N, /force/Fy_N, /force/torque_Nm      rotational runs only, same layout
//     /force/Fz_N                                     3D runs only: the out-of-plane force on the tool [N]
//     /frames/NNNN/   (4-digit zero-padded snapshot index, attribute t_s [s])
//       2D (plane strain; the particles have no z):
//         x_m (N x 2), v_m_s (N x 2), rho_kg_m3, p_Pa, von_mises_Pa, eps_p   double
//         body (uint8: 0 workpiece, 1 fixed, 2 tool)
//         v_xyz_m_s (N x 3: v_m_s with vz = 0; what the XDMF attribute "v_m_s" reads)
//         tool_outline_m (K x 2, when the caller passes the tool outline)
//         optional extra datasets (add_frame_dataset), e.g. T_K
//       3D (Particles::z sized), the same datasets except:
//         x_m (N x 3), v_m_s (N x 3; the XDMF vector reads it directly, no v_xyz_m_s)
//         stress_dev_Pa (N x 6) the deviatoric stress, columns in kStressDevComponents order
//           xx, yy, zz, xy, yz, xz (ParaView's component order of a 6-component array); string
//           attribute "components" = kStressDevComponents
//         tool_outline_m (K x 2, the profile polygon at the frame's pose, as in 2D) and, when the
//           caller passes a tool half width w > 0, the profile extruded over z in [-w, w]:
//           tool_surface_m (2K x 3: the K outline vertices at z = -w, then the K at z = +w; attribute
//           half_width_m = w) and tool_triangles (int32, (4K - 4) x 3 indices into tool_surface_m:
//           per outline edge two side triangles, then both caps triangulated by ear clipping; every
//           triangle counter-clockwise seen from outside, so its normal points out of the tool)
//     /xdmf/particle_index_<N>   int32 0 ... N-1, the XDMF Polyvertex connectivity
//     every dataset has a string attribute "units" (dataset_units(): "m", "m/s", "Pa", "1", ...)
//       von_mises_Pa = sqrt(1.5 (sxx^2 + syy^2 + szz^2 + 2 sxy^2)) from the deviatoric stress (2D);
//       sqrt(1.5 (sxx^2 + syy^2 + szz^2 + 2 (sxy^2 + syz^2 + sxz^2))) from all six components (3D).
//   <stem>.xmf          temporal collection of the frames (see xdmf.hpp); HDF5 file named by basename
//   <stem>_force.csv    header "t_s,Fc_N,Ff_N[,Fx_N,Fy_N,torque_Nm]", one row per force sample
//   <stem> is the HDF5 path without its extension (".h5").
//
// CRASH SAFETY
//   Force samples are buffered in memory and written (HDF5 + CSV) only by flush(); flush() also
//   calls H5Fflush. write_frame() writes the frame, flushes everything and then rewrites the XDMF
//   file atomically. Between those calls the writer does not touch the files, so a process killed
//   with kill -9 leaves an HDF5 file that opens, holds the force series up to the last flush and
//   every completed frame, and has status "running"; the .xmf lists exactly those frames.
//   (The files use the default, oldest HDF5 superblock format: no "file open" flag is left behind
//   that would need h5clear.) Samples accumulate in memory up to kAutoFlushSamples, then flush()
//   runs by itself.
//
// OVERWRITE SAFETY
//   check_writable(path, overwrite) runs before the simulation and throws std::runtime_error naming
//   the path and the reason if the directory is missing / not a directory / not writable, if the
//   path is a directory, or if any of the three output files exists and overwrite is false. It
//   creates, truncates and removes nothing. The constructor calls it again.
//   - No output file exists: the files are written directly under their final names.
//   - overwrite == true and some output file exists: the new run is STAGED under
//     "<stem>.partial.h5", "<stem>.partial.xmf", "<stem>.partial_force.csv" (stale staging files of
//     an earlier crashed run are replaced). The earlier result stays untouched. Only
//     close("completed") promotes the staged files onto the final names (each by an atomic
//     rename; the XDMF is rewritten to name the final HDF5 file). Any other final status
//     (interrupted, unstable, destructor without close) leaves the earlier result intact and the
//     staged trio in place, itself a consistent set that ParaView opens.
//   final_h5_path() tells where the data is after close().
//
// NON-FINITE DATA
//   Every value written is checked. If any is NaN/Inf, close("completed") records
//   "unstable: non-finite value in <dataset> at t_s=<t>" instead; the caller may also pass its own
//   "unstable: <reason>" (e.g. from a health check). The values themselves are written as they are
//   (for diagnosis), but never under status "completed".
#include <H5Cpp.h>

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <initializer_list>
#include <string>
#include <vector>

#include "drivers/xdmf.hpp"
#include "sph/particles.hpp"

namespace cc::drivers {

// Root attribute body_codes: what the values of the per-particle dataset "body" mean.
inline constexpr const char* kBodyCodes = "0 workpiece, 1 fixed (clamped boundary), 2 tool (SPH tool particles)";

// The column order of the 3-D frame dataset stress_dev_Pa (its attribute "components"). It is the order
// in which ParaView names the components of a 6-component array (XX, YY, ZZ, XY, YZ, XZ), so the names
// ParaView shows are the components stored.
inline constexpr const char* kStressDevComponents = "xx,yy,zz,xy,yz,xz";

// Triangulation of a simple polygon given as x0, y0, x1, y1, ... [m] (K >= 3 vertices, counter-clockwise,
// first vertex not repeated) by ear clipping: K - 2 triangles (fewer only where collinear vertices are
// dropped), each a triple of vertex indices ordered counter-clockwise, so their areas add up to the
// polygon's. Convex or not. Throws std::invalid_argument naming the problem if the polygon is not
// counter-clockwise (signed area <= 0), has a non-finite coordinate or no ear can be found (self-crossing).
std::vector<std::array<std::int32_t, 3>> triangulate_polygon(std::span<const double> xy_m);

// The closed surface of the polygon xy_m (as above) extruded over z in [-half_width_m, half_width_m]:
// vertices_m = 2K x 3 (the K vertices at z = -w, then at z = +w), triangles = T x 3 indices, T = 2K side
// triangles (edge k: (k, k+1, K+k+1) and (k, K+k+1, K+k), indices mod K within each layer) followed by
// the caps (z = +w: triangulate_polygon's triangles, counter-clockwise seen from +z; z = -w: the same
// reversed), so that every normal points outwards. Throws std::invalid_argument if half_width_m is not
// a finite number > 0 [m] or the polygon is rejected by triangulate_polygon.
struct ExtrudedSurface {
  std::vector<double> vertices_m;        // 2K x 3, row-major [m]
  std::vector<std::int32_t> triangles;   // T x 3, row-major
};
ExtrudedSurface extrude_polygon(std::span<const double> xy_m, double half_width_m);

// The units attribute of a dataset from the unit suffix of its name (the file's naming rule):
// "_m_s" m/s, "_kg_m3" kg/m^3, "_Pa" Pa, "_Nm" N m, "_N" N, "_K" K, "_s" s, "_m" m; any other
// name is dimensionless, "1" (eps_p, damage, body, particle indices).
std::string dataset_units(const std::string& name);

// One sample of the heat series (thermal runs): q_tool_W = heat flow into the tool [W] for the full width b,
// T_interface_K = hottest workpiece particle in contact with the tool [K] (NaN: none in contact),
// T_tool_K = the tool's hottest point [K].
struct ThermalSample {
  double q_tool_W = 0.0, T_interface_K = 0.0, T_tool_K = 0.0;
};

class RunWriter {
 public:
  static constexpr std::size_t kForceChunk = 1024;         // chunk length of /force/* [samples]
  static constexpr std::size_t kAutoFlushSamples = 8192;   // buffered samples before auto flush()

  // The three output paths that belong to an HDF5 path (final and staging names).
  struct Paths {
    std::string h5, xmf, csv;
  };
  static Paths final_paths(const std::string& h5_path);
  static Paths staging_paths(const std::string& h5_path);
  // The stem every file of a run is named from: the HDF5 path without ".h5", ".hdf5" or ".hdf".
  static std::string stem(const std::string& h5_path);

  // Throws std::runtime_error("output '<path>': <reason>") if the run could not write its output.
  // Creates, truncates and removes nothing.
  static void check_writable(const std::string& h5_path, bool overwrite);

  // Opens the output (see OVERWRITE SAFETY), writes cutcompare_version and status="running" and
  // creates the force datasets (Fx/Fy/torque too when `rotational`).
  // out_of_plane (3D runs): /force also holds Fz_N, the tool's out-of-plane force [N].
  RunWriter(const std::string& h5_path, bool overwrite, bool rotational, bool thermal = false,
            bool out_of_plane = false);
  RunWriter(const RunWriter&) = delete;
  RunWriter& operator=(const RunWriter&) = delete;
  // Closes with status "interrupted" if close() was not called; never throws.
  ~RunWriter();

  // Root attributes; an existing attribute of the same name is replaced (any type).
  void set_attribute(const std::string& name, double value);
  void set_attribute(const std::string& name, long value);
  void set_attribute(const std::string& name, const std::string& value);
  void set_attribute(const std::string& name, const char* value) {
    set_attribute(name, std::string(value));
  }
  template <std::integral T>
    requires(!std::same_as<T, bool> && !std::same_as<T, long>)
  void set_attribute(const std::string& name, T value) {
    set_attribute(name, static_cast<long>(value));
  }

  // Buffers one force sample (t [s], forces [N], torque [N m]); Fx/Fy/torque are stored only for
  // rotational runs. Written by the next flush().
  // Thermal runs (constructed with `thermal`) also store the ThermalSample.
  using ThermalSample = cc::drivers::ThermalSample;
  void append_force(double t_s, double Fc_N, double Ff_N, double Fx_N = 0.0, double Fy_N = 0.0,
                    double torque_Nm = 0.0, const ThermalSample& heat = {}, double Fz_N = 0.0);

  // Writes snapshot /frames/NNNN of all particles at time t_s, flushes, rewrites the XDMF.
  // Returns the frame index NNNN.
  // The particles are 3D when particles.z is sized (then vz, sxz, syz must be too): the frame has the
  // 3-D layout of the FILE CONTRACT. The first frame writes the root attribute `dimension` (2 or 3); a
  // later frame of the other dimension is refused (std::runtime_error).
  // tool_outline_m: the tool's outline polygon at t_s (sph::Tool::outline_m(), world [m], x0, y0,
  // x1, y1, ..., counter-clockwise), stored as tool_outline_m (K x 2); empty: none. It is drawn as the
  // XDMF "tool" grid: a closed polyline when tool_half_width_m == 0, and, when tool_half_width_m > 0
  // (3-D particles only), as the closed triangle surface of the outline extruded over z in
  // [-tool_half_width_m, tool_half_width_m] [m] (tool_surface_m, tool_triangles; extrude_polygon()).
  // Throws std::runtime_error naming the argument if tool_half_width_m is negative or not finite, or is
  // > 0 without an outline or with 2-D particles.
  std::size_t write_frame(double t_s, const cc::sph::Particles& particles,
                          std::span<const double> tool_outline_m = {}, double tool_half_width_m = 0.0);

  // Adds a per-particle dataset `name` (values.size() == n_points * components) to the frame
  // written last (e.g. "T_K"), flushes and rewrites the XDMF. Throws if there is no frame yet, the
  // size does not match or the name exists in that frame.
  // `units` becomes the dataset's units attribute; empty: dataset_units(name).
  void add_frame_dataset(const std::string& name, std::span<const double> values,
                         std::size_t components = 1, const std::string& units = "");

  // Writes buffered force samples to HDF5 and CSV, H5Fflush, flushes the CSV stream.
  void flush();

  // Sets the final status ("completed", "interrupted", "unstable: <reason>"), flushes, closes the
  // files and, for a staged run that completed, promotes it. Returns the status actually stored
  // (a "completed" becomes "unstable: ..." if non-finite data was written). Idempotent: a second
  // call does nothing and returns the stored status.
  std::string close(const std::string& status);

  bool is_open() const { return open_; }
  bool staged() const { return staged_; }
  bool rotational() const { return rotational_; }
  // Where the HDF5 file is now (the staging name while a staged run is open or if it did not
  // complete; the final name otherwise).
  const std::string& final_h5_path() const { return current_.h5; }
  const Paths& current_paths() const { return current_; }
  // First non-finite value written, e.g. "/force/Fc_N at t_s=1.2e-05"; empty if none.
  const std::string& first_non_finite() const { return non_finite_; }
  std::size_t n_force_samples() const { return n_force_written_ + force_buf_.front().size(); }
  std::size_t n_frames() const { return frames_.size(); }

 private:
  void note_non_finite(std::span<const double> v, const std::string& what, double t_s);
  // The kinematics and stress of one frame into its group. 2D: x_m, v_m_s (N x 2), v_xyz_m_s, von_mises_Pa;
  // 3D: x_m, v_m_s (N x 3), stress_dev_Pa, von_mises_Pa from six components.
  void interleave(std::size_t n, std::initializer_list<const double*> cols);
  void write_frame_2d(H5::Group& g, const std::string& group, double t_s, const cc::sph::Particles& P);
  void write_frame_3d(H5::Group& g, const std::string& group, double t_s, const cc::sph::Particles& P);
  void rewrite_xdmf();
  void write_root_string(const std::string& name, const std::string& value);

  Paths final_, current_;
  bool out_of_plane_ = false;
  bool staged_ = false, rotational_ = false, thermal_ = false, open_ = false;
  std::string stored_status_;
  std::unique_ptr<H5::H5File> file_;
  std::FILE* csv_ = nullptr;
  std::vector<std::string> force_names_;       // dataset names under /force, in CSV column order
  std::vector<std::vector<double>> force_buf_;  // one buffer per force dataset (t_s first)
  std::size_t n_force_written_ = 0;
  std::vector<XdmfFrame> frames_;
  int dimension_ = 0;  // 2 or 3 from the first frame (root attribute "dimension"); 0 before it
  std::string non_finite_;
  std::vector<double> scratch_;
};

// Minimal reader for tests and post-processing (HDF5 C++ API). All methods throw
// std::runtime_error with the object name if it does not exist.
class RunReader {
 public:
  explicit RunReader(const std::string& h5_path);
  bool has_attribute(const std::string& name) const;  // root attribute
  std::vector<std::string> attribute_names() const;   // root attributes
  double attribute_double(const std::string& name) const;
  long attribute_long(const std::string& name) const;
  std::string attribute_string(const std::string& name) const;
  // Attribute of an object (group or dataset) at an absolute path.
  double object_attribute_double(const std::string& object_path, const std::string& name) const;
  std::string object_attribute_string(const std::string& object_path, const std::string& name) const;
  bool exists(const std::string& path) const;  // group or dataset, e.g. "/frames/0000/x_m"
  std::vector<std::int32_t> read_i32(const std::string& dataset_path) const;
  std::vector<unsigned long long> shape(const std::string& dataset_path) const;
  std::vector<unsigned long long> max_shape(const std::string& dataset_path) const;
  bool chunked(const std::string& dataset_path) const;
  std::vector<double> read_doubles(const std::string& dataset_path) const;  // row-major
  std::vector<std::uint8_t> read_u8(const std::string& dataset_path) const;
  std::vector<std::string> frame_groups() const;  // sorted names under /frames, e.g. "0000"

 private:
  std::unique_ptr<H5::H5File> file_;
  std::string path_;
};

}  // namespace cc::drivers
