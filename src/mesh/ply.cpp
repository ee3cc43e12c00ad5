// PLY writer and reader (see ply.hpp).
#include "mesh/ply.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "mesh/taubin_smoothing.hpp"
#include "runtime/atomic_file.hpp"
#include "runtime/errors.hpp"
#include "runtime/input_file.hpp"

namespace arfluid::mesh {

namespace {

template <class T>
void put(std::string& out, T v) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes, bytes + sizeof(T));
  out.append(bytes, sizeof(T));
}

}  // namespace

void write_ply(const std::string& path, const Mesh& mesh) {
  if (mesh.normals.size() != mesh.positions.size() || mesh.indices.size() % 3 != 0) {
    throw std::invalid_argument("write_ply: mesh needs one normal per vertex and whole triangles");
  }
  std::string data;
  data.reserve(256 + mesh.positions.size() * 24 + mesh.triangle_count() * 13);
  std::ostringstream header;
  header << "ply\nformat binary_little_endian 1.0\n"
         << "comment arfluid liquid surface\n"
         << "comment frame_id " << mesh.frame_id << " t_ns " << mesh.t_ns << "\n"
         << "element vertex " << mesh.positions.size() << "\n"
         << "property float x\nproperty float y\nproperty float z\n"
         << "property float nx\nproperty float ny\nproperty float nz\n"
         << "element face " << mesh.triangle_count() << "\n"
         << "property list uchar uint vertex_indices\nend_header\n";
  data += header.str();
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    for (int a = 0; a < 3; ++a) put(data, mesh.positions[v][a]);
    for (int a = 0; a < 3; ++a) put(data, mesh.normals[v][a]);
  }
  for (size_t t = 0; t < mesh.indices.size(); t += 3) {
    put(data, uint8_t{3});
    for (int e = 0; e < 3; ++e) put(data, mesh.indices[t + e]);
  }

  write_file_atomically(path, data, "the mesh");
}

namespace {

enum class Type { i8, u8, i16, u16, i32, u32, f32, f64 };

bool parse_type(const std::string& s, Type& t) {
  static const std::pair<const char*, Type> kNames[] = {
      {"char", Type::i8},     {"int8", Type::i8},     {"uchar", Type::u8},   {"uint8", Type::u8},
      {"short", Type::i16},   {"int16", Type::i16},   {"ushort", Type::u16}, {"uint16", Type::u16},
      {"int", Type::i32},     {"int32", Type::i32},   {"uint", Type::u32},   {"uint32", Type::u32},
      {"float", Type::f32},   {"float32", Type::f32}, {"double", Type::f64}, {"float64", Type::f64}};
  for (const auto& [name, type] : kNames) {
    if (s == name) {
      t = type;
      return true;
    }
  }
  return false;
}

size_t size_of(Type t) {
  switch (t) {
    case Type::i8:
    case Type::u8: return 1;
    case Type::i16:
    case Type::u16: return 2;
    case Type::i32:
    case Type::u32:
    case Type::f32: return 4;
    case Type::f64: return 8;
  }
  return 0;
}

struct Property {
  std::string name;
  bool is_list = false;
  Type count_type = Type::u8;
  Type type = Type::f32;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
};

enum class Format { ascii, binary_le, binary_be };

// Reads the values of the data section, binary or ascii, with a location for errors.
class Cursor {
 public:
  Cursor(const std::string& path, const std::string& data, size_t pos, Format format)
      : path_(path), data_(data), pos_(pos), format_(format) {}

  double next(Type t, const char* where, uint64_t index) {
    if (format_ == Format::ascii) return next_ascii(where, index);
    const size_t n = size_of(t);
    if (data_.size() - pos_ < n) fail(where, index, "the file ends inside it");
    char bytes[8];
    std::memcpy(bytes, data_.data() + pos_, n);
    pos_ += n;
    const bool swap = (format_ == Format::binary_le) != (std::endian::native == std::endian::little);
    if (swap) std::reverse(bytes, bytes + n);
    switch (t) {
      case Type::i8: return get<int8_t>(bytes);
      case Type::u8: return get<uint8_t>(bytes);
      case Type::i16: return get<int16_t>(bytes);
      case Type::u16: return get<uint16_t>(bytes);
      case Type::i32: return get<int32_t>(bytes);
      case Type::u32: return get<uint32_t>(bytes);
      case Type::f32: return get<float>(bytes);
      case Type::f64: return get<double>(bytes);
    }
    return 0;
  }

  size_t remaining() const { return data_.size() - pos_; }

  [[noreturn]] void fail(const char* where, uint64_t index, const std::string& fault) const {
    throw InputError(path_, std::string(where) + " " + std::to_string(index) + ": " + fault);
  }

 private:
  template <class T>
  static double get(const char* bytes) {
    T v;
    std::memcpy(&v, bytes, sizeof(T));
    return static_cast<double>(v);
  }

  double next_ascii(const char* where, uint64_t index) {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    if (pos_ == data_.size()) fail(where, index, "the file ends inside it");
    size_t end = pos_;
    while (end < data_.size() && !std::isspace(static_cast<unsigned char>(data_[end]))) ++end;
    double v = 0;
    const auto [ptr, ec] = std::from_chars(data_.data() + pos_, data_.data() + end, v);
    if (ec != std::errc() || ptr != data_.data() + end) {
      fail(where, index, "'" + data_.substr(pos_, end - pos_) + "' is not a number");
    }
    pos_ = end;
    return v;
  }

  const std::string& path_;
  const std::string& data_;
  size_t pos_;
  Format format_;
};

}  // namespace

Mesh read_ply(const std::string& path) {
  check_input_file(path, "PLY file");
  std::string data;
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(path, std::string("cannot open file: ") + std::strerror(errno));
    std::ostringstream ss;
    ss << f.rdbuf();
    data = ss.str();
  }

  // Header: lines up to "end_header".
  size_t pos = 0;
  int line_no = 0;
  auto next_line = [&](std::string& line) {
    if (pos >= data.size()) return false;
    const size_t nl = data.find('\n', pos);
    const size_t end = nl == std::string::npos ? data.size() : nl;
    line = data.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = nl == std::string::npos ? data.size() : nl + 1;
    ++line_no;
    return true;
  };
  auto header_error = [&](const std::string& fault) {
    throw InputError(path, "header line " + std::to_string(line_no) + ": " + fault);
  };

  std::string line;
  if (!next_line(line) || line != "ply") throw InputError(path, "not a PLY file (the first line is not 'ply')");
  Format format = Format::ascii;
  bool have_format = false;
  bool ended = false;
  Mesh mesh;
  std::vector<Element> elements;
  while (next_line(line)) {
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "end_header") {
      ended = true;
      break;
    }
    if (keyword.empty() || keyword == "obj_info") continue;
    if (keyword == "comment") {
      std::string tag;
      words >> tag;
      if (tag == "frame_id") {
        std::string t_tag;
        words >> mesh.frame_id >> t_tag >> mesh.t_ns;
      }
      continue;
    }
    if (keyword == "format") {
      std::string name, version;
      words >> name >> version;
      if (name == "ascii") format = Format::ascii;
      else if (name == "binary_little_endian") format = Format::binary_le;
      else if (name == "binary_big_endian") format = Format::binary_be;
      else header_error("unknown format '" + name + "'");
      if (version != "1.0") header_error("unsupported version '" + version + "'");
      have_format = true;
    } else if (keyword == "element") {
      Element e;
      if (!(words >> e.name >> e.count)) header_error("'element' needs a name and a count");
      elements.push_back(e);
    } else if (keyword == "property") {
      if (elements.empty()) header_error("'property' before any 'element'");
      Property p;
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type >> p.name;
        p.is_list = true;
        if (!parse_type(count_type, p.count_type) || !parse_type(item_type, p.type)) {
          header_error("unknown list types '" + count_type + " " + item_type + "'");
        }
      } else {
        words >> p.name;
        if (!parse_type(type, p.type)) header_error("unknown property type '" + type + "'");
      }
      if (p.name.empty()) header_error("property without a name");
      elements.back().properties.push_back(p);
    } else {
      header_error("unknown keyword '" + keyword + "'");
    }
  }
  if (!ended) throw InputError(path, "the header has no 'end_header' line");
  if (!have_format) throw InputError(path, "the header has no 'format' line");

  const Element* vertex_el = nullptr;
  for (const Element& e : elements) {
    if (e.name == "vertex") vertex_el = &e;
  }
  if (!vertex_el) throw InputError(path, "no 'vertex' element");
  int xyz[3] = {-1, -1, -1}, nxyz[3] = {-1, -1, -1};
  for (size_t i = 0; i < vertex_el->properties.size(); ++i) {
    const std::string& n = vertex_el->properties[i].name;
    for (int a = 0; a < 3; ++a) {
      if (n == std::string(1, "xyz"[a])) xyz[a] = static_cast<int>(i);
      if (n == std::string("n") + "xyz"[a]) nxyz[a] = static_cast<int>(i);
    }
  }
  if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) throw InputError(path, "the vertex element lacks x, y or z");
  const bool have_normals = nxyz[0] >= 0 && nxyz[1] >= 0 && nxyz[2] >= 0;

  Cursor cursor(path, data, pos, format);
  std::vector<double> row;
  for (const Element& e : elements) {
    // Refuse counts the file cannot hold before allocating for them.
    size_t min_bytes = 0;
    for (const Property& p : e.properties) min_bytes += p.is_list ? size_of(p.count_type) : size_of(p.type);
    if (format == Format::ascii) min_bytes = e.properties.size();  // at least a digit per value
    if (min_bytes > 0 && e.count > cursor.remaining() / min_bytes) {
      throw InputError(path, "declares " + std::to_string(e.count) + " " + e.name + " elements, more than the file holds");
    }
    const bool is_vertex = &e == vertex_el;
    const bool is_face = e.name == "face";
    if (is_vertex) {
      mesh.positions.reserve(e.count);
      if (have_normals) mesh.normals.reserve(e.count);
    }
    const char* where = is_vertex ? "vertex" : is_face ? "face" : "element";
    for (uint64_t index = 0; index < e.count; ++index) {
      row.clear();
      for (const Property& p : e.properties) {
        if (!p.is_list) {
          row.push_back(cursor.next(p.type, where, index));
          continue;
        }
        const double count = cursor.next(p.count_type, where, index);
        if (!(count >= 0 && count <= 1e6) || count != std::floor(count)) cursor.fail(where, index, "bad list length");
        const bool indices = is_face && (p.name == "vertex_indices" || p.name == "vertex_index");
        std::vector<uint32_t> polygon;
        for (int i = 0; i < static_cast<int>(count); ++i) {
          const double v = cursor.next(p.type, where, index);
          if (!indices) continue;
          if (!(v >= 0 && v < static_cast<double>(vertex_el->count)) || v != std::floor(v)) {
            cursor.fail(where, index, "refers to vertex " + std::to_string(v) + " of " + std::to_string(vertex_el->count));
          }
          polygon.push_back(static_cast<uint32_t>(v));
        }
        if (!indices) continue;
        if (polygon.size() < 3) cursor.fail(where, index, "has fewer than 3 vertices");
        for (size_t i = 1; i + 1 < polygon.size(); ++i) {
          mesh.indices.insert(mesh.indices.end(), {polygon[0], polygon[i], polygon[i + 1]});
        }
      }
      if (is_vertex) {
        const Eigen::Vector3f p(row[xyz[0]], row[xyz[1]], row[xyz[2]]);
        if (!p.allFinite()) cursor.fail(where, index, "has a non-finite coordinate");
        mesh.positions.push_back(p);
        if (have_normals) {
          // Kept bit for bit when unit already; other tools' unnormalised ones are normalised.
          Eigen::Vector3f n(row[nxyz[0]], row[nxyz[1]], row[nxyz[2]]);
          const float len = n.norm();
          if (len > 0.0f && std::abs(len - 1.0f) > 1e-3f) n /= len;
          mesh.normals.push_back(n);
        }
      }
    }
  }
  if (!have_normals) recompute_normals(mesh);
  update_bounds(mesh);
  return mesh;
}

}  // namespace arfluid::mesh
