#pragma once
// Command-line and TOML configuration layer of the cutcompare driver.
//
// One table of option specifications (options.cpp) drives three things: the CLI11 parser and its --help text
// (every description carries the unit in [brackets], the default and the allowed range), the TOML config reader
// (each key is the option name without the leading dashes: `resolution = 12`, `t-end-ms = 0.1`,
// `cf = [0, 0.17]` or `cf = "0,0.17"`), and options_to_toml() for provenance.
//
// Precedence: built-in default < config file (--config FILE) < command line.
//
// Bad input never throws out of parse_options() and never prints: it returns Action::Exit, exit code 2 and one
// message that names the field (its CLI spelling, or the config key and line) and the allowed range. --help,
// --version and --print-config return Action::Exit, exit code 0 and the text to print on stdout. The caller
// prints `message` (stdout when exit_code == 0, stderr otherwise) and `warnings` (stderr, unless --quiet).
//
// Scene/tool-specific options: an option the chosen scene or tool does not use (e.g. --feed-mm with
// --scene rotational, --cf with --tool sph) is an error on the command line; coming from a config file it is
// ignored with a warning, so one config file can serve both scenes.
//
// Output naming (--out):
//   --tool sph : PATH is the HDF5 file; default <run dir>/<scene>_sph.h5
//   --tool fem : PATH is the HDF5 file; default <run dir>/<scene>_fem_cf<CF>.h5  (e.g. <run dir>/orthogonal_fem_cf0.17.h5)
//   --tool all : PATH is a directory;   default <run dir>; it receives <scene>_sph.h5 and one <scene>_fem_cf<CF>.h5
//                per coefficient of --cf. planned_runs() lists the runs and their files in the order to run them.
//   <run dir> = runs/<scene>-<UTC time>, a directory no earlier run used (run_directory.hpp), so the same
//   command runs again without --overwrite; runs/latest points to the newest.
// An existing output file is an error unless --overwrite is given. Relative paths (--out, also in a config
// file) are relative to the working directory, not to the config file.
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/thread_governor.hpp"
#include "drivers/tool_model.hpp"
#include "sph/kernel.hpp"
#include "sph/material_jc.hpp"
#include "sph/solver.hpp"
#include "sph/wall_state.hpp"

namespace cc::drivers {

// The solver's own choices (sph/solver.hpp, sph/material_jc.hpp) are used as they are; only the scene's
// clamp is the driver's.
enum class Support { Right, RightBottom };           // orthogonal workpiece clamp: 3 fixed layers each

const char* to_string(Support s);
enum class Sides { Free, Periodic };                 // 3D: the slab's faces at z = +-b/2 (--sides)
const char* to_string(Sides s);
const char* to_string(cc::sph::ToolWallState s);     // "evolved" | "extrapolated" (--sph-tool-state)

// Every field carries its unit in the name (or in the comment where it is a count or dimensionless).
// Defaults marked (assumption) are values the paper does not give (docs/scenes.md).
// Default simulated time of the orthogonal scene [ms]: the run's steady window is its second half, and the
// default SPH.NO.F force settles by about 0.15 ms (docs/numerics.md §5.2), so 0.3 ms gives a window that is
// steady for every tool model (0.2 ms left SPH.NO.F still rising through the window).
inline constexpr double kOrthogonalTEndMs = 0.3;
// 3D defaults (--dimension 3; docs/scenes.md): the resolution when --resolution is not given, and the orthogonal
// slab's width / feed when --width-mm is not given, chosen so that the default 3D comparison runs in minutes
// (docs/performance.md, 3D); the paper's 4 mm is --width-mm 4.
inline constexpr int kThreeDResolution = 4;
inline constexpr double kThreeDWidthOverFeed = 1.0;

struct Options {
  // --- scene and tool -----------------------------------------------------------------------------------------
  std::string scene = "orthogonal";      // --scene: a name of the scene table (scene_models(), scene.hpp)
  std::string tool = "all";               // --tool: a name of the tool-model registry, or all (default: every
                                          //   model; those with uses_cf once per CF)
  const ToolRegistry* tool_models = &builtin_tool_models();  // the registry --tool chooses from (parse_options)
  std::vector<double> cf_list;            // --cf  Coulomb coefficients of the FE tool runs [-], each in [0, 2].
                                          //   fem: one value, default {0.17}; all: default {0, 0.17}; sph: empty
  bool cf_given = false;                  // --cf came from the command line or the config file
  int resolution = 10;                    // --resolution particles across the uncut chip thickness (orthogonal)
                                          //   or the radial depth (rotational) [count], 4..200
  int dimension = 2;                      // --dimension 2 (plane strain) | 3 (a slab of width b, issue 33)
  Sides sides = Sides::Free;              // --sides free|periodic: the slab's z faces (3D; periodic: orthogonal only)
  bool resolution_given = false;          // --resolution came from the command line or the config file
  double t_end_ms = kOrthogonalTEndMs;    // --t-end-ms simulated time [ms], (0, 100]. Orthogonal default 0.3;
                                          //   rotational default NaN = unset: the whole engagement (scene computes)
  bool t_end_given = false;

  // --- orthogonal scene ---------------------------------------------------------------------------------------
  double speed_m_min = 800.0;             // --speed-m-min cutting speed [m/min], (0, 10000]
  double feed_mm = 0.4;                   // --feed-mm feed = uncut chip thickness [mm], (0, 10]
  double length_mm = 3.0;                 // --length-mm workpiece length L [mm], (0, 1000] (assumption); default
                                          //   follows the cut: default_length_mm() (set by parse_options)
  bool length_given = false;
  double height_mm = 1.0;                 // --height-mm workpiece height H [mm], (0, 1000] (assumption)
  Support support = Support::RightBottom; // --support right|right-bottom (right = the paper's condition)

  // --- tool profile (both scenes) -----------------------------------------------------------------------------
  double rake_deg = 17.5;                 // --rake-deg rake angle [deg], (-45, 90)
  double clearance_deg = 7.0;             // --clearance-deg clearance angle [deg], (0, 45] (assumption)
  double edge_radius_um = 0.0;            // --edge-radius-um cutting-edge radius [um], [0, 1000]; 0 = sharp (assumption)
  double width_mm = 4.0;                  // --width-mm out-of-plane width b (depth of cut) [mm], (0, 1000];
                                          //   default 4 orthogonal (3D: the feed, kThreeDWidthOverFeed), 0.1
                                          //   rotational; 2D: the forces per unit width times b; 3D: the slab
  bool width_given = false;

  // --- SPH.NO.F tool ------------------------------------------------------------------------------------------
  cc::sph::ToolWallState sph_tool_state = cc::sph::ToolWallState::Extrapolated;  // --sph-tool-state extrapolated|evolved
  bool sph_tool_viscosity = false;        // --sph-tool-viscosity on|off: artificial viscosity on tool-workpiece pairs

  // --- rotational scene ---------------------------------------------------------------------------------------
  double tip_speed_m_s = 19.89;           // --tip-speed-m-s tangential speed of the tool tip [m/s], (0, 1000]
  double radial_depth_mm = 0.2;           // --radial-depth-mm how far the tip dips below the surface [mm], (0, 10]
  double tool_radius_mm = 10.0;           // --tool-radius-mm radius O -> tool tip [mm], (0, 10000] (assumption)

  // --- output -------------------------------------------------------------------------------------------------
  std::string out_path;                   // --out HDF5 file (sph, fem) or directory (all); see the header comment
  bool out_given = false;
  std::string run_dir;                    // without --out: the new directory runs/<scene>-<UTC time> ("" with --out)
  bool overwrite = false;                 // --overwrite replace existing output files
  int frames = 10;                        // --frames particle snapshots [count], 0..100000; the last state is
                                          //   always among them; 0 = none

  // --- run ----------------------------------------------------------------------------------------------------
  int threads = 1;                        // --threads worker threads [count], 1..256; default all cores
  bool threads_given = false;
  ThreadPolicy thread_policy = ThreadPolicy::Adaptive;  // --thread-policy adaptive|fixed (drivers/thread_governor.hpp)
  bool quiet = false;                     // --quiet no progress output
  double checkpoint_every_ms = 0.0;       // --checkpoint-every-ms restart file interval [ms] of simulated time,
                                          //   [0, 100]; 0 = only when interrupted (drivers/checkpoint.hpp)
  std::string restart_path;               // --restart continue the run saved in this restart file ("" = none)
  std::string config_path;                // --config TOML file that was read ("" = none)

  // --- solver -------------------------------------------------------------------------------------------------
  double cfl = 0.3;                       // --cfl Courant number [-], (0, 2]; > stable limit allowed (stability study)
  cc::sph::KernelType kernel = cc::sph::KernelType::CubicSpline;  // --kernel cubic|wendland
  double h_over_dx = 1.5;                 // --h-over-dx smoothing length / particle spacing [-], [1, 2.5]
  double xsph = 0.5;                      // --xsph XSPH coefficient [-], [0, 1]; 0 = off
  double av_alpha = 1.0;                  // --av-alpha artificial viscosity alpha [-], [0, 10]
  double av_beta = 1.0;                   // --av-beta artificial viscosity beta [-], [0, 10]
  double art_stress = 0.3;                // --art-stress artificial stress coefficient [-], [0, 1]; 0 = off
  double penalty_alpha = 0.1;             // --penalty-alpha FE-tool contact penalty scale [-], (0, 4)
  double ramp_us = 2.0;                   // --ramp-us tool start ramp (velocity 0 -> full) [us], [0, 1000]
  cc::sph::ContinuityForm continuity = cc::sph::ContinuityForm::Volume;  // --continuity volume|mass
  bool gradient_correction = false;
  cc::sph::PairList pair_list = cc::sph::PairList::Cluster;  // --pair-list cluster|half|full (same physics)
  cc::sph::Precision precision = cc::sph::Precision::Double;  // --precision double|mixed (pair terms' scalar type)
  bool contact_fcl = true;                // --contact-query fcl|exact (FE tool proximity)
  double sample_us = 0.5;                 // --sample-us force sample interval [us], (0, 1000]       // --gradient-correction Randles-Libersky correction of grad v
  int health_every = 10;                  // --health-every steps between health checks [count], 1..1000000
  double rho_ratio_min = 0.9;             // --rho-ratio-min lower density-ratio bound of the health check [-], (0, 1)
  double rho_ratio_max = 1.1;             // --rho-ratio-max upper density-ratio bound of the health check [-], (1, 10]

  // --- workpiece material (sph/material_jc.hpp) ------------------------------------------------------------
  // The jc-* / cp / taylor-quinney options apply only to --material jc, jc-d* only to --damage jc (an error on
  // the command line otherwise, a warning from a config file). Defaults: validation/data/materials.csv (A2024-T351).
  // --material epp|jc (epp = paper Table 2, sigma_y 440 MPa)
  cc::sph::MaterialModel material = cc::sph::MaterialModel::ElasticPerfectlyPlastic;
  cc::sph::DamageModel damage = cc::sph::DamageModel::None;  // --damage none|jc (jc requires --material jc)
  double jc_a_mpa = 352.0;                // --jc-a-mpa JC A [MPa], (0, 1e4]
  double jc_b_mpa = 440.0;                // --jc-b-mpa JC B [MPa], [0, 1e4]
  double jc_n = 0.42;                     // --jc-n JC n [-], (0, 2]
  double jc_c = 0.0083;                   // --jc-c JC C [-], [0, 1]
  double jc_m = 1.0;                      // --jc-m JC m [-], [0, 10]; 0 = no thermal softening
  double jc_epsdot0 = 1.0;                // --jc-epsdot0 JC reference plastic strain rate [1/s], (0, 1e9]
  double jc_tmelt_c = 520.0;              // --jc-tmelt-c melting temperature [degC], (-273.15, 1e4]
  double jc_troom_c = 25.0;               // --jc-troom-c room/reference (and initial) temperature [degC]
  double cp_j_kg_k = 875.0;               // --cp specific heat [J/(kg K)], (0, 1e5]
  double taylor_quinney = 0.9;            // --taylor-quinney plastic work fraction turned into heat [-], [0, 1]
  double jc_d1 = 0.13, jc_d2 = 0.13, jc_d3 = -1.5, jc_d4 = 0.011, jc_d5 = 0.0;  // --jc-d1..--jc-d5 [-]

  // --- heat (sph/thermal.hpp; defaults validation/data/materials.csv) ------------------------------------------
  // --thermal off|adiabatic|conduction: default off (epp), adiabatic (jc; off is refused there). --cp and
  // --taylor-quinney apply to every thermal mode, the rest to conduction only (interface-* to the FE tool).
  cc::sph::ThermalMode thermal = cc::sph::ThermalMode::Off;
  double conductivity_w_mk = 121.0;       // --conductivity workpiece conductivity [W/(m K)], (0, 1e4]
  double tool_conductivity_w_mk = 50.0;   // --tool-conductivity [W/(m K)], (0, 1e4]
  double tool_cp_j_kg_k = 400.0;          // --tool-cp tool specific heat [J/(kg K)], (0, 1e5]
  double tool_density_kg_m3 = 11900.0;    // --tool-density tool density for its heat capacity [kg/m^3], (0, 1e5]
  double interface_conductance = 1e7;     // --interface-conductance FE tool-chip conductance h [W/(m^2 K)], [0, 1e12]
  double friction_heat_to_tool = 0.1;     // --friction-heat-to-tool FE share of the friction heat into the tool [-], [0, 1]

  // --- guards -------------------------------------------------------------------------------------------------
  double max_particles = 20e6;            // --max-particles refuse runs with more estimated particles [count], [1, 1e12]
  double estimated_particles = 0;         // filled by parse_options: particles of the largest planned run [count]
  double estimated_memory_bytes = 0;      // filled by parse_options: ~1 KiB per particle [B]

  // --- provenance ---------------------------------------------------------------------------------------------
  std::string command_line;               // argv joined with spaces (arguments with blanks quoted)
  std::vector<std::string> explicit_options;  // names (without dashes) set by the command line or the config

  // Initial particle spacing dx [mm]: the scene's depth (feed or radial depth) / resolution.
  double dx_mm() const;
  // Smoothing length h = h_over_dx * dx [mm].
  double h_mm() const;
  // The tool models this run runs (--tool: one, or all of the registry), in run order.
  std::vector<const ToolModel*> chosen_tools() const { return tool_models->chosen(tool); }
};

struct ParseResult {
  enum class Action { Run, Exit } action = Action::Run;
  int exit_code = 0;                      // 0 for Run / help / version / print-config; 2 for bad input
  std::string message;                    // help, version or TOML text (code 0) or the error (code 2)
  std::vector<std::string> warnings;      // non-fatal notes (ignored config keys, unresolved edge radius...)
  Options options;                        // valid only when action == Run (or after --print-config)
};

// Parses argv (argv[0] = program name). Never prints, never calls exit(). --tool chooses from `tools`
// (which must outlive the options and the runs planned from them).
ParseResult parse_options(int argc, const char* const* argv, const ToolRegistry& tools = builtin_tool_models());

// Every option as TOML, one `key = value` per line in --help order, readable back with --config. Options the
// run does not use (the other scene's parameters, cf with --tool sph, an unset t-end-ms) are written as comments.
std::string options_to_toml(const Options&);

// One planned simulation: one tool model (with one Coulomb coefficient where it uses one) and its output file.
struct PlannedRun {
  const ToolModel* model = nullptr;       // an entry of Options::tool_models
  double cf = 0.0;                        // Coulomb coefficient [-]; 0 for a model without one
  std::string out_path;                   // HDF5 file
};
std::vector<PlannedRun> planned_runs(const Options&);

// Rough particle count of one run (workpiece + tool), used by the size guard:
//   orthogonal: (L/dx + 6) (H/dx + 3) + tool;  rotational: ((arc + 4a)/dx + 6) (2a/dx + 3) + tool,
//   arc = 2 sqrt(2 R a - a^2) the engaged chord; tool = (3 * resolution + 3)^2 particles.
double estimate_particles(const Options&);
// Shortest decimal text for a coefficient, as used in file names: 0 -> "0", 0.17 -> "0.17".
std::string format_cf(double cf);

inline constexpr int kExitBadInput = 2;
inline constexpr double kBytesPerParticle = 1024.0;

}  // namespace cc::drivers
