#pragma once
// The XDMF sidecar of fields.h5: XML that makes ParaView and VisIt open a run as a time
// series of points (Polyvertex topology) with their fields, the data staying in the
// HDF5 file. Rewritten (temporary name, then renamed) after every snapshot, so it lists
// exactly the snapshots that are on the disk.

#include <cstddef>
#include <string>
#include <vector>

namespace orthopd {

struct XdmfField {
  std::string name;  // "damage"
  int components;    // 1: scalar, 2: vector (x, y)
};

struct XdmfSnapshot {
  double t;           // s
  std::string group;  // "/snapshots/000003"
};

struct XdmfLayout {
  std::string h5_file;    // relative to the .xmf file: "fields.h5"
  std::string grid_name;  // the scene name
  std::size_t points = 0;
  std::string positions;  // dataset of the (points, 2) reference positions: "/points/xy"
  // Dataset 0 .. points-1 (int32): the Polyvertex connectivity. ParaView's Xdmf3 readers
  // make no cells without it.
  std::string vertices;
  std::vector<XdmfField> fields;  // each a dataset named like the field in every snapshot group
};

std::string xdmf_text(const XdmfLayout& layout, const std::vector<XdmfSnapshot>& snapshots);

}  // namespace orthopd
