#include "drivers/xdmf.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "drivers/text.hpp"

namespace cc::drivers {

namespace {

std::string fmt_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

const char* attribute_type(std::size_t components) {
  if (components == 1) return "Scalar";
  if (components == 2 || components == 3) return "Vector";
  return "Matrix";
}

void append_data_item(std::string& out, const std::string& indent, std::size_t n,
                      std::size_t components, const std::string& number_type, int precision,
                      const std::string& h5_basename, const std::string& dataset_path) {
  out += indent;
  out += "<DataItem Dimensions=\"" + std::to_string(n);
  if (components != 1) out += " " + std::to_string(components);
  out += "\" NumberType=\"" + escape_xml(number_type) + "\" Precision=\"" +
         std::to_string(precision) + "\" Format=\"HDF\">";
  out += escape_xml(h5_basename + ":" + dataset_path);
  out += "</DataItem>\n";
}

}  // namespace

std::string xdmf_document(const std::string& h5_basename, std::span<const XdmfFrame> frames) {
  std::string out;
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n";
  out += "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n";
  out += "  <Domain>\n";
  out += "    <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const XdmfFrame& f : frames) {
    const std::string name = f.group.substr(f.group.find_last_of('/') + 1);
    out += "      <Grid Name=\"frame_" + escape_xml(name) +
           "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
    out += "        <Time Value=\"" + fmt_double(f.t_s) + "\"/>\n";
    out += "        <Grid Name=\"particles\" GridType=\"Uniform\">\n";
    out += "          <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" +
           std::to_string(f.n_points) + "\" NodesPerElement=\"1\"";
    if (f.connectivity_dataset.empty()) {
      out += "/>\n";
    } else {
      out += ">\n";
      append_data_item(out, "            ", f.n_points, 1, "Int", 4, h5_basename,
                       f.connectivity_dataset);
      out += "          </Topology>\n";
    }
    if (f.dimension != 2 && f.dimension != 3) {
      throw std::invalid_argument("xdmf_document: frame " + f.group + " has dimension " +
                                  std::to_string(f.dimension) + "; allowed: 2 or 3");
    }
    const std::size_t dim = static_cast<std::size_t>(f.dimension);
    out += std::string("          <Geometry GeometryType=\"") + (dim == 3 ? "XYZ" : "XY") + "\">\n";
    append_data_item(out, "            ", f.n_points, dim, "Float", 8, h5_basename,
                     f.group + "/" + f.geometry_dataset);
    out += "          </Geometry>\n";
    for (const XdmfField& a : f.fields) {
      out += "          <Attribute Name=\"" + escape_xml(a.name) + "\" AttributeType=\"" +
             attribute_type(a.components) + "\" Center=\"Node\">\n";
      append_data_item(out, "            ", f.n_points, a.components, a.number_type, a.precision,
                       h5_basename, f.group + "/" + (a.dataset.empty() ? a.name : a.dataset));
      out += "          </Attribute>\n";
    }
    out += "        </Grid>\n";
    if (f.n_tool_vertices > 0 && f.n_tool_triangles > 0) {
      // 3D: the extruded tool as a closed triangle surface (connectivity T x 3 in the HDF5 file)
      out += "        <Grid Name=\"tool\" GridType=\"Uniform\">\n";
      out += "          <Topology TopologyType=\"Triangle\" NumberOfElements=\"" +
             std::to_string(f.n_tool_triangles) + "\" NodesPerElement=\"3\">\n";
      append_data_item(out, "            ", f.n_tool_triangles, 3, "Int", 4, h5_basename,
                       f.group + "/" + f.tool_triangles_dataset);
      out += "          </Topology>\n";
      out += "          <Geometry GeometryType=\"XYZ\">\n";
      append_data_item(out, "            ", f.n_tool_vertices, 3, "Float", 8, h5_basename,
                       f.group + "/" + f.tool_dataset);
      out += "          </Geometry>\n";
      out += "        </Grid>\n";
    } else if (f.n_tool_vertices > 0) {
      const std::size_t k = f.n_tool_vertices;
      out += "        <Grid Name=\"tool\" GridType=\"Uniform\">\n";
      out += "          <Topology TopologyType=\"Polyline\" NumberOfElements=\"1\" NodesPerElement=\"" +
             std::to_string(k + 1) + "\">\n";
      out += "            <DataItem Dimensions=\"" + std::to_string(k + 1) +
             "\" NumberType=\"Int\" Precision=\"4\" Format=\"XML\">";
      for (std::size_t i = 0; i <= k; ++i) {
        if (i) out += ' ';
        out += std::to_string(i % k);
      }
      out += "</DataItem>\n";
      out += "          </Topology>\n";
      out += "          <Geometry GeometryType=\"XY\">\n";
      append_data_item(out, "            ", k, 2, "Float", 8, h5_basename, f.group + "/" + f.tool_dataset);
      out += "          </Geometry>\n";
      out += "        </Grid>\n";
    }
    out += "      </Grid>\n";
  }
  out += "    </Grid>\n";
  out += "  </Domain>\n";
  out += "</Xdmf>\n";
  return out;
}

void write_text_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) {
    throw std::runtime_error("cannot write '" + tmp + "': " + std::strerror(errno));
  }
  const std::size_t written = std::fwrite(content.data(), 1, content.size(), f);
  const bool ok = written == content.size() && std::fflush(f) == 0;
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write '" + tmp + "': " + std::strerror(errno));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
  }
}

}  // namespace cc::drivers
