#pragma once
// XDMF (version 3) companion file for a cutcompare HDF5 run file.
//
// The document is a temporal collection with one entry per snapshot group /frames/NNNN of the HDF5
// file. Each entry is a spatial collection of up to two uniform grids:
//   "particles": Polyvertex topology with EXPLICIT connectivity 0 ... N-1 (an int32 dataset of the
//     HDF5 file, XdmfFrame::connectivity_dataset), so every ParaView reader (XDMFReader, Xdmf3ReaderS,
//     Xdmf3ReaderT) builds one vertex cell per particle (with implicit connectivity the Xdmf3 readers
//     build none and draw nothing); geometry "XY" (2D, N x 2) or "XYZ" (3D, N x 3; XdmfFrame::dimension)
//     from /frames/NNNN/x_m; one node-centred attribute per per-particle dataset of the frame. A field
//     may name a different dataset than its attribute name (XdmfField::dataset): the 2-D velocity is
//     shown as the 3-component "v_m_s" (vz = 0) read from a padded dataset, because the Xdmf3 readers
//     keep a 2-component vector as 2 components, which Calculator and Glyph do not take as a vector; in
//     3D "v_m_s" reads the N x 3 dataset v_m_s itself.
//     Attribute types by component count: 1 Scalar, 2 or 3 Vector, any other Matrix. A 6-component
//     field (the 3-D stress_dev_Pa) is a "Matrix", not a "Tensor6": ParaView 5.11's XDMFReader expands
//     a Tensor6 to 9 components (reading the 6 values as xx, xy, xz, yy, yz, zz), while the Xdmf3
//     readers keep 6; as a Matrix every reader keeps the 6 components as stored, and ParaView names the
//     components of any 6-component array XX, YY, ZZ, XY, YZ, XZ (the order the writer stores).
//   "tool" (only when XdmfFrame::n_tool_vertices > 0):
//     2D outline (n_tool_triangles == 0): one closed Polyline cell (K + 1 nodes, the first repeated;
//       connectivity inline), geometry "XY" from the K x 2 dataset XdmfFrame::tool_dataset of the frame;
//     3D surface (n_tool_triangles > 0): a Triangle topology of n_tool_triangles cells whose int32
//       connectivity (T x 3) is the frame's dataset tool_triangles_dataset, geometry "XYZ" from the
//       n_tool_vertices x 3 dataset tool_dataset (then "tool_surface_m").
// Time is the frame's t_s on the spatial collection.
// DataItems name the HDF5 file by its BASENAME only ("run.h5:/frames/0000/x_m"), so the .h5/.xmf pair
// can be moved together to another directory. ParaView opens it with its XDMF readers.
//
// The writer (output_h5.cpp) rewrites the whole document after every frame through
// write_text_file_atomic(), so the file on disk is always a complete, well-formed document, also
// after a crash.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace cc::drivers {

// One per-particle dataset of a frame as the XDMF document describes it.
struct XdmfField {
  std::string name;                 // attribute name, and dataset name inside the frame group, e.g. "p_Pa"
  std::size_t components = 1;       // 1: Scalar, 2 or 3: Vector, other: Matrix
  std::string number_type = "Float";  // XDMF NumberType: "Float", "UChar", "Int", ...
  int precision = 8;                // bytes per value (8 for double, 1 for uint8)
  std::string dataset;              // dataset inside the frame group if it differs from name
};

// One snapshot group of the HDF5 file.
struct XdmfFrame {
  std::string group;                // absolute group path, e.g. "/frames/0003"
  double t_s = 0.0;                 // simulated time [s]
  std::size_t n_points = 0;         // number of particles in the frame
  int dimension = 2;                // 2: geometry "XY" (N x 2), 3: geometry "XYZ" (N x 3)
  std::string geometry_dataset = "x_m";  // N x dimension positions [m] inside the group
  std::vector<XdmfField> fields;    // attributes (geometry dataset excluded)
  std::string connectivity_dataset;  // absolute path of the int32 0 ... N-1 dataset; empty: implicit
  std::size_t n_tool_vertices = 0;   // 2D: K vertices of the outline; 3D surface: 2K; 0: no tool grid
  std::string tool_dataset = "tool_outline_m";  // K x 2 outline [m] (2D) or 2K x 3 surface [m] (3D)
  std::size_t n_tool_triangles = 0;  // > 0: the tool is a triangle surface (3D), see the header comment
  std::string tool_triangles_dataset = "tool_triangles";  // T x 3 int32 vertex indices inside the group
};

// The complete XDMF document for `frames` stored in the HDF5 file whose basename is `h5_basename`.
std::string xdmf_document(const std::string& h5_basename, std::span<const XdmfFrame> frames);

// Writes `content` to "<path>.tmp" and renames it onto `path` (atomic on POSIX file systems), so
// readers see either the previous or the new complete file. Throws std::runtime_error on failure.
void write_text_file_atomic(const std::string& path, const std::string& content);

}  // namespace cc::drivers
