#include "orthopd/output/xdmf.hpp"

#include <charconv>

namespace orthopd {

namespace {

// XML's five entities (the scene's TOML strings escape another set: scene_text.hpp).
std::string escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// Shortest text that reads back as the same double.
std::string number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string data_item(const XdmfLayout& l, std::size_t columns, const std::string& dataset,
                      const char* type = "NumberType=\"Float\" Precision=\"8\"") {
  // Appends, not a chain of operator+: GCC 12 warns (-Wrestrict) on the chain.
  std::string x = "<DataItem Dimensions=\"";
  x += std::to_string(l.points);
  if (columns > 1) {
    x += ' ';
    x += std::to_string(columns);
  }
  x += "\" ";
  x += type;
  x += " Format=\"HDF\">";
  x += escaped(l.h5_file);
  x += ":";
  x += escaped(dataset);
  x += "</DataItem>";
  return x;
}

}  // namespace

std::string xdmf_text(const XdmfLayout& l, const std::vector<XdmfSnapshot>& snapshots) {
  std::string x = "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n";
  x += "<Xdmf Version=\"3.0\">\n <Domain>\n";
  x += "  <Grid Name=\"" + escaped(l.grid_name) + "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  const std::string n = std::to_string(l.points);
  for (const XdmfSnapshot& s : snapshots) {
    x += "   <Grid Name=\"" + escaped(l.grid_name) + " t=" + number(s.t) + "\" GridType=\"Uniform\">\n";
    x += "    <Time Value=\"" + number(s.t) + "\"/>\n";
    x += "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + n + "\" NodesPerElement=\"1\">\n     " +
         data_item(l, 1, l.vertices, "NumberType=\"Int\" Precision=\"4\"") + "\n    </Topology>\n";
    x += "    <Geometry GeometryType=\"XY\">\n     " + data_item(l, 2, l.positions) + "\n    </Geometry>\n";
    for (const XdmfField& f : l.fields) {
      x += "    <Attribute Name=\"" + escaped(f.name) + "\" AttributeType=\"" +
           (f.components > 1 ? "Vector" : "Scalar") + "\" Center=\"Node\">\n     " +
           data_item(l, static_cast<std::size_t>(f.components), s.group + "/" + f.name) + "\n    </Attribute>\n";
    }
    x += "   </Grid>\n";
  }
  x += "  </Grid>\n </Domain>\n</Xdmf>\n";
  return x;
}

}  // namespace orthopd
