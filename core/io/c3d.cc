#include "core/io/c3d.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "core/util/atomic_file.h"
#include "core/util/error.h"

namespace skeltrack {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the C3D code assumes a little-endian host");

constexpr size_t kBlockBytes = 512;
constexpr uint8_t kHeaderKey = 0x50;
constexpr double kMaxCoordinateMm = 1e12;

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    const auto ua = static_cast<unsigned char>(a[i]);
    const auto ub = static_cast<unsigned char>(b[i]);
    if (std::toupper(ua) != std::toupper(ub)) return false;
  }
  return true;
}

std::string TrimBlanks(std::string_view s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0' || s.back() == '\t' ||
                        s.back() == '\r' || s.back() == '\n')) {
    s.remove_suffix(1);
  }
  while (!s.empty() && (s.front() == ' ' || s.front() == '\0' || s.front() == '\t')) {
    s.remove_prefix(1);
  }
  return std::string(s);
}

std::string ToUpper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

float FloatFromBits(uint32_t bits) { return std::bit_cast<float>(bits); }
uint32_t BitsFromFloat(float f) { return std::bit_cast<uint32_t>(f); }

// Bounds-checked decoding of the file's numbers in its processor's format.
class Decoder {
 public:
  Decoder(std::string_view bytes, const std::string& file)
      : bytes_(reinterpret_cast<const uint8_t*>(bytes.data())),
        size_(bytes.size()),
        file_(file) {}

  void set_processor(C3dProcessor p) { processor_ = p; }
  C3dProcessor processor() const { return processor_; }
  size_t size() const { return size_; }
  const uint8_t* data() const { return bytes_; }

  [[noreturn]] void Fail(size_t offset, const std::string& field,
                         const std::string& what) const {
    throw InputError(file_, 0, field, fmt::format("byte {}: {}", offset, what));
  }
  void Need(size_t offset, size_t n, const std::string& field) const {
    if (offset > size_ || n > size_ - offset) {
      Fail(offset, field,
           fmt::format("file is truncated (needs {} bytes, has {})", n,
                       offset > size_ ? 0 : size_ - offset));
    }
  }
  uint8_t U8(size_t offset, const std::string& field) const {
    Need(offset, 1, field);
    return bytes_[offset];
  }
  int8_t S8(size_t offset, const std::string& field) const {
    return static_cast<int8_t>(U8(offset, field));
  }
  uint16_t U16(size_t offset, const std::string& field) const {
    Need(offset, 2, field);
    return U16Unchecked(bytes_ + offset);
  }
  int16_t S16(size_t offset, const std::string& field) const {
    return static_cast<int16_t>(U16(offset, field));
  }
  float F32(size_t offset, const std::string& field) const {
    Need(offset, 4, field);
    return F32Unchecked(bytes_ + offset);
  }
  uint16_t U16Unchecked(const uint8_t* p) const {
    if (processor_ == C3dProcessor::kMips) {
      return static_cast<uint16_t>((p[0] << 8) | p[1]);
    }
    return static_cast<uint16_t>(p[0] | (p[1] << 8));
  }
  float F32Unchecked(const uint8_t* p) const {
    switch (processor_) {
      case C3dProcessor::kDec:
        return DecToFloat(p);
      case C3dProcessor::kMips:
        return FloatFromBits((static_cast<uint32_t>(p[0]) << 24) |
                             (static_cast<uint32_t>(p[1]) << 16) |
                             (static_cast<uint32_t>(p[2]) << 8) | p[3]);
      case C3dProcessor::kIntel:
        break;
    }
    uint32_t bits = 0;
    std::memcpy(&bits, p, 4);
    return FloatFromBits(bits);
  }

 private:
  const uint8_t* bytes_;
  size_t size_;
  const std::string& file_;
  C3dProcessor processor_ = C3dProcessor::kIntel;
};

void AppendU16(std::vector<uint8_t>* out, uint16_t v) {
  out->push_back(static_cast<uint8_t>(v & 0xff));
  out->push_back(static_cast<uint8_t>(v >> 8));
}
void AppendF32(std::vector<uint8_t>* out, float f) {
  const uint32_t bits = BitsFromFloat(f);
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<uint8_t>(bits >> (8 * i)));
}

// The parameters of the file as a flat list, before grouping.
struct RawParameter {
  int group_id = 0;
  C3dParameter parameter;
};

struct ParsedSection {
  std::vector<C3dGroup> groups;
  std::vector<std::string> warnings;
};

// Reads the parameter section starting at `start` (User Guide ch. 3). Records
// are chained by their "offset to next" word; that word, not the description
// length byte, decides where the next record starts, so a record with a
// missing description byte (mocap36.c3d's POINT:LABELS) or junk after its data
// does not derail the walk. A broken record is dropped with a warning.
ParsedSection ParseParameterSection(const Decoder& d, size_t start, size_t limit) {
  ParsedSection out;
  std::vector<RawParameter> params;
  size_t pos = start + 4;
  while (pos + 2 <= limit) {
    const int8_t nchars = static_cast<int8_t>(d.data()[pos]);
    const int8_t id = static_cast<int8_t>(d.data()[pos + 1]);
    if (nchars == 0 || id == 0) break;
    const size_t name_len = static_cast<size_t>(std::abs(static_cast<int>(nchars)));
    const size_t offset_pos = pos + 2 + name_len;
    if (offset_pos + 2 > limit) {
      out.warnings.push_back(
          fmt::format("parameter section ends inside a record header at byte {}", pos));
      break;
    }
    std::string name = ToUpper(TrimBlanks(
        std::string_view(reinterpret_cast<const char*>(d.data() + pos + 2), name_len)));
    const uint16_t offset = d.U16Unchecked(d.data() + offset_pos);
    size_t next = offset == 0 ? limit : offset_pos + offset;
    bool last = offset == 0;
    if (next > limit) {
      out.warnings.push_back(fmt::format(
          "record '{}' at byte {} points past the parameter section; treated as last",
          name, pos));
      next = limit;
      last = true;
    }
    const size_t body = offset_pos + 2;
    auto read_description = [&](size_t at) -> std::string {
      if (at >= next) return "";
      size_t len = d.data()[at];
      if (at + 1 + len > next) len = next > at + 1 ? next - at - 1 : 0;
      return TrimBlanks(
          std::string_view(reinterpret_cast<const char*>(d.data() + at + 1), len));
    };
    if (id < 0) {
      C3dGroup group;
      group.id = -id;
      group.name = name;
      group.locked = nchars < 0;
      group.description = read_description(body);
      const bool duplicate =
          std::any_of(out.groups.begin(), out.groups.end(),
                      [&](const C3dGroup& g) { return g.id == group.id; });
      if (duplicate) {
        out.warnings.push_back(fmt::format(
            "group id {} ('{}') defined twice; second ignored", group.id, name));
      } else {
        out.groups.push_back(std::move(group));
      }
    } else {
      RawParameter raw;
      raw.group_id = id;
      C3dParameter& p = raw.parameter;
      p.name = name;
      p.locked = nchars < 0;
      bool ok = body + 2 <= next;
      int type = 0;
      size_t ndims = 0;
      if (ok) {
        type = static_cast<int8_t>(d.data()[body]);
        ndims = d.data()[body + 1];
        ok = (type == -1 || type == 1 || type == 2 || type == 4) &&
             body + 2 + ndims <= next;
      }
      size_t count = 1;
      if (ok) {
        for (size_t i = 0; i < ndims; ++i) {
          p.dimensions.push_back(d.data()[body + 2 + i]);
          count *= p.dimensions.back();
        }
        ok = body + 2 + ndims + count * std::abs(type) <= next;
      }
      if (!ok) {
        out.warnings.push_back(fmt::format(
            "parameter '{}' at byte {} is malformed (type {}, {} dimensions); dropped",
            name, pos, type, ndims));
      } else {
        p.type = static_cast<C3dType>(type);
        const uint8_t* src = d.data() + body + 2 + ndims;
        const size_t width = static_cast<size_t>(std::abs(type));
        p.data.reserve(count * width);
        for (size_t i = 0; i < count; ++i) {
          const uint8_t* e = src + i * width;
          if (p.type == C3dType::kInt16) {
            AppendU16(&p.data, d.U16Unchecked(e));
          } else if (p.type == C3dType::kFloat) {
            AppendF32(&p.data, d.F32Unchecked(e));
          } else {
            p.data.push_back(*e);
          }
        }
        p.description = read_description(body + 2 + ndims + count * width);
        params.push_back(std::move(raw));
      }
    }
    if (last) break;
    pos = next;
  }
  std::vector<std::string> duplicates;
  for (RawParameter& raw : params) {
    auto it = std::find_if(out.groups.begin(), out.groups.end(),
                           [&](const C3dGroup& g) { return g.id == raw.group_id; });
    if (it == out.groups.end()) {
      out.warnings.push_back(
          fmt::format("parameter '{}' names group id {}, which is not "
                      "defined; a group was made for it",
                      raw.parameter.name, raw.group_id));
      C3dGroup group;
      group.id = raw.group_id;
      group.name = fmt::format("GROUP{}", raw.group_id);
      out.groups.push_back(std::move(group));
      it = out.groups.end() - 1;
    }
    if (it->Find(raw.parameter.name)) {
      duplicates.push_back(it->name + ":" + raw.parameter.name);
      continue;
    }
    it->parameters.push_back(std::move(raw.parameter));
  }
  if (!duplicates.empty()) {
    std::string list;
    for (size_t i = 0; i < duplicates.size() && i < 3; ++i) {
      list += (i ? ", " : "") + duplicates[i];
    }
    out.warnings.push_back(
        fmt::format("{} parameters appear twice ({}{}); the first of "
                    "each is kept",
                    duplicates.size(), list, duplicates.size() > 3 ? ", ..." : ""));
  }
  return out;
}

// Concatenates NAME, NAME2, NAME3, ... (the C3D convention for more than 255
// strings, User Guide ch. 5 "POINT:LABELS2").
std::vector<std::string> ConcatenatedStrings(const C3dGroup* group,
                                             const std::string& name) {
  std::vector<std::string> out;
  if (!group) return out;
  for (int i = 1; i < 100; ++i) {
    const std::string key = i == 1 ? name : fmt::format("{}{}", name, i);
    const C3dParameter* p = group->Find(key);
    if (!p) {
      if (i == 1) continue;  // LABELS2 may exist even when LABELS is broken
      break;
    }
    if (p->type != C3dType::kChar) continue;
    std::vector<std::string> s = p->Strings();
    out.insert(out.end(), s.begin(), s.end());
    if (out.size() > 65535) break;
  }
  return out;
}

// A parameter holding a frame count or field number: int16 parameters store
// counts up to 65535 as unsigned; float ones (the >65535-frame convention) as
// floats.
std::optional<double> CountParameter(const C3dParameter* p) {
  if (!p || p->NumElements() < 1 || p->type == C3dType::kChar) return std::nullopt;
  if (p->type == C3dType::kInt16) {
    uint16_t v = 0;
    std::memcpy(&v, p->data.data(), 2);
    return static_cast<double>(v);
  }
  const double v = p->Number(0);
  if (!std::isfinite(v) || v < 0 || v > 1e12) return std::nullopt;
  return std::floor(v);
}

// TRIAL:ACTUAL_*_FIELD: two unsigned 16-bit words, low then high (Vicon's
// convention for files longer than 65535 frames).
std::optional<int64_t> FieldParameter(const C3dParameter* p) {
  if (!p || p->type != C3dType::kInt16 || p->NumElements() < 2) return std::nullopt;
  uint16_t lo = 0;
  uint16_t hi = 0;
  std::memcpy(&lo, p->data.data(), 2);
  std::memcpy(&hi, p->data.data() + 2, 2);
  return static_cast<int64_t>(lo) + (static_cast<int64_t>(hi) << 16);
}

}  // namespace

// VAX F-floating (as DEC processors write it) to IEEE-754. The two 16-bit
// halves are swapped relative to IEEE; the exponent bias is 128 with the
// hidden bit at 0.1b, so value = 0.1m x 2^(e-128) (VAX Architecture Reference
// Manual, ch. 1.3.4).
float DecToFloat(const uint8_t* b) {
  const uint32_t bits = static_cast<uint32_t>(b[2]) | (static_cast<uint32_t>(b[3]) << 8) |
                        (static_cast<uint32_t>(b[0]) << 16) |
                        (static_cast<uint32_t>(b[1]) << 24);
  const int exponent = static_cast<int>((bits >> 23) & 0xff);
  if (exponent == 0) return 0.0f;  // zero (or a reserved operand, read as zero)
  const double mantissa = static_cast<double>((bits & 0x7fffff) | 0x800000);
  double value = std::ldexp(mantissa, exponent - 128 - 24);
  if (bits & 0x80000000u) value = -value;
  return static_cast<float>(value);
}

void FloatToDec(float f, uint8_t* out) {
  uint32_t vax = 0;
  if (f != 0.0f && std::isfinite(f)) {
    int e = 0;
    const double m = std::frexp(std::fabs(static_cast<double>(f)), &e);  // [0.5, 1)
    const int exponent = e + 128;
    if (exponent > 0 && exponent < 256) {
      const auto mantissa =
          static_cast<uint32_t>(std::llround(std::ldexp(m, 24))) & 0x7fffffu;
      vax =
          (f < 0 ? 0x80000000u : 0u) | (static_cast<uint32_t>(exponent) << 23) | mantissa;
    }
  }
  out[0] = static_cast<uint8_t>((vax >> 16) & 0xff);
  out[1] = static_cast<uint8_t>((vax >> 24) & 0xff);
  out[2] = static_cast<uint8_t>(vax & 0xff);
  out[3] = static_cast<uint8_t>((vax >> 8) & 0xff);
}

std::string_view ToString(C3dProcessor processor) {
  switch (processor) {
    case C3dProcessor::kIntel:
      return "intel";
    case C3dProcessor::kDec:
      return "dec";
    case C3dProcessor::kMips:
      return "mips";
  }
  return "unknown";
}

size_t C3dParameter::NumElements() const {
  size_t n = 1;
  for (int d : dimensions) n *= static_cast<size_t>(d);
  return n;
}

double C3dParameter::Number(size_t i) const {
  switch (type) {
    case C3dType::kChar:
      return 0.0;
    case C3dType::kByte:
      return i < data.size() ? data[i] : 0.0;
    case C3dType::kInt16: {
      if (2 * i + 2 > data.size()) return 0.0;
      int16_t v = 0;
      std::memcpy(&v, data.data() + 2 * i, 2);
      return v;
    }
    case C3dType::kFloat: {
      if (4 * i + 4 > data.size()) return 0.0;
      float v = 0.0f;
      std::memcpy(&v, data.data() + 4 * i, 4);
      return v;
    }
  }
  return 0.0;
}

std::vector<double> C3dParameter::Numbers() const {
  std::vector<double> out;
  if (type == C3dType::kChar) return out;
  const size_t n = NumElements();
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) out.push_back(Number(i));
  return out;
}

std::vector<std::string> C3dParameter::Strings() const {
  std::vector<std::string> out;
  if (type != C3dType::kChar) return out;
  const auto* chars = reinterpret_cast<const char*>(data.data());
  if (dimensions.empty()) {
    out.push_back(TrimBlanks(std::string_view(chars, data.size())));
    return out;
  }
  const size_t len = static_cast<size_t>(dimensions[0]);
  size_t n = 1;
  for (size_t i = 1; i < dimensions.size(); ++i) n *= static_cast<size_t>(dimensions[i]);
  if (dimensions.size() == 1) n = 1;
  // Zero-length strings take no bytes, so the dimensions alone could ask for
  // billions of them; no C3D holds more than 65535 of anything.
  n = std::min<size_t>(n, len > 0 ? data.size() / len : 65535);
  for (size_t i = 0; i < n; ++i) {
    if ((i + 1) * len > data.size()) {
      out.emplace_back();
      continue;
    }
    out.push_back(TrimBlanks(std::string_view(chars + i * len, len)));
  }
  return out;
}

C3dParameter C3dParameter::FromStrings(const std::string& name,
                                       const std::vector<std::string>& strings,
                                       const std::string& description) {
  C3dParameter p;
  p.name = name;
  p.description = description;
  p.type = C3dType::kChar;
  size_t len = 1;
  for (const std::string& s : strings) len = std::max(len, s.size());
  len = std::min<size_t>(len, 255);
  p.dimensions = {static_cast<int>(len), static_cast<int>(strings.size())};
  p.data.assign(len * strings.size(), ' ');
  for (size_t i = 0; i < strings.size(); ++i) {
    std::memcpy(p.data.data() + i * len, strings[i].data(),
                std::min(len, strings[i].size()));
  }
  return p;
}

C3dParameter C3dParameter::FromString(const std::string& name, const std::string& text,
                                      const std::string& description) {
  C3dParameter p;
  p.name = name;
  p.description = description;
  p.type = C3dType::kChar;
  const size_t len = std::min<size_t>(text.size(), 255);
  p.dimensions = {static_cast<int>(len)};
  p.data.assign(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(len));
  return p;
}

C3dParameter C3dParameter::FromInt16s(const std::string& name,
                                      const std::vector<int>& values, bool scalar,
                                      const std::string& description) {
  C3dParameter p;
  p.name = name;
  p.description = description;
  p.type = C3dType::kInt16;
  if (!scalar || values.size() != 1) p.dimensions = {static_cast<int>(values.size())};
  for (int v : values) AppendU16(&p.data, static_cast<uint16_t>(v & 0xffff));
  return p;
}

C3dParameter C3dParameter::FromFloats(const std::string& name,
                                      const std::vector<float>& values, bool scalar,
                                      const std::string& description) {
  C3dParameter p;
  p.name = name;
  p.description = description;
  p.type = C3dType::kFloat;
  if (!scalar || values.size() != 1) p.dimensions = {static_cast<int>(values.size())};
  for (float v : values) AppendF32(&p.data, v);
  return p;
}

const C3dParameter* C3dGroup::Find(std::string_view name) const {
  for (const C3dParameter& p : parameters) {
    if (EqualsIgnoreCase(p.name, name)) return &p;
  }
  return nullptr;
}

void C3dGroup::Set(C3dParameter parameter) {
  for (C3dParameter& p : parameters) {
    if (EqualsIgnoreCase(p.name, parameter.name)) {
      const bool locked = p.locked;
      p = std::move(parameter);
      p.locked = p.locked || locked;
      return;
    }
  }
  parameters.push_back(std::move(parameter));
}

void C3dGroup::Remove(std::string_view name) {
  parameters.erase(std::remove_if(parameters.begin(), parameters.end(),
                                  [&](const C3dParameter& p) {
                                    return EqualsIgnoreCase(p.name, name);
                                  }),
                   parameters.end());
}

const C3dGroup* C3dFile::FindGroup(std::string_view name) const {
  for (const C3dGroup& g : groups) {
    if (EqualsIgnoreCase(g.name, name)) return &g;
  }
  return nullptr;
}

C3dGroup* C3dFile::FindGroup(std::string_view name) {
  for (C3dGroup& g : groups) {
    if (EqualsIgnoreCase(g.name, name)) return &g;
  }
  return nullptr;
}

const C3dParameter* C3dFile::FindParameter(std::string_view group,
                                           std::string_view name) const {
  const C3dGroup* g = FindGroup(group);
  return g ? g->Find(name) : nullptr;
}

C3dFile ParseC3d(std::string_view bytes, const std::string& file) {
  C3dFile c3d;
  Decoder d(bytes, file);
  if (bytes.size() < kBlockBytes) {
    d.Fail(0, "header",
           fmt::format("file is {} bytes, shorter than the 512-byte "
                       "C3D header",
                       bytes.size()));
  }
  const uint8_t param_block = d.U8(0, "header word 1");
  if (d.U8(1, "header word 1") != kHeaderKey) {
    d.Fail(1, "header word 1",
           fmt::format("not a C3D file (key byte is 0x{:02x}, expected 0x50)",
                       d.U8(1, "header word 1")));
  }
  if (param_block < 1) d.Fail(0, "header word 1", "parameter section block is 0");
  const size_t param_start = (static_cast<size_t>(param_block) - 1) * kBlockBytes;
  d.Need(param_start, 4, "parameter section header");
  const uint8_t processor_byte = d.U8(param_start + 3, "parameter section processor");
  if (processor_byte < 84 || processor_byte > 86) {
    d.Fail(param_start + 3, "parameter section processor",
           fmt::format("unknown processor type {} (84 Intel, 85 DEC, 86 MIPS)",
                       processor_byte));
  }
  c3d.processor = static_cast<C3dProcessor>(processor_byte);
  d.set_processor(c3d.processor);

  // Header words (1-based word numbers as in the User Guide, ch. 2).
  const int header_points = d.U16(2, "header word 2 (points)");
  const int header_analog = d.U16(4, "header word 3 (analog values per frame)");
  const int header_first = d.U16(6, "header word 4 (first frame)");
  const int header_last = d.U16(8, "header word 5 (last frame)");
  const float header_scale = d.F32(12, "header word 7 (scale)");
  const int header_data_start = d.U16(16, "header word 9 (data start)");
  const float header_rate = d.F32(20, "header word 11 (frame rate)");

  // The parameter section ends where the data starts (when the header says
  // so sensibly) or after the number of blocks it declares.
  const uint8_t declared_blocks = d.U8(param_start + 2, "parameter section blocks");
  size_t param_limit = param_start + std::max<size_t>(declared_blocks, 1) * kBlockBytes;
  if (header_data_start > param_block) {
    param_limit =
        std::max(param_limit, (static_cast<size_t>(header_data_start) - 1) * kBlockBytes);
  }
  param_limit = std::min(param_limit, bytes.size());
  ParsedSection section = ParseParameterSection(d, param_start, param_limit);
  c3d.groups = std::move(section.groups);
  c3d.warnings = std::move(section.warnings);
  auto warn = [&](std::string text) { c3d.warnings.push_back(std::move(text)); };

  const C3dGroup* point = c3d.FindGroup("POINT");
  if (!point) warn("no POINT group; using the header only");
  auto point_param = [&](std::string_view name) -> const C3dParameter* {
    return point ? point->Find(name) : nullptr;
  };

  // Number of points: the header word lays the data out; POINT:USED names them.
  int num_points = header_points;
  if (const C3dParameter* used = point_param("USED"); used && used->NumElements() >= 1) {
    const int used_points = static_cast<int>(CountParameter(used).value_or(0));
    if (used_points != header_points) {
      warn(fmt::format("POINT:USED = {} but the header says {} points; using the header",
                       used_points, header_points));
    }
  }

  // Scale: POINT:SCALE, else the header; its sign says float (< 0) or int16.
  float scale = header_scale;
  if (const C3dParameter* s = point_param("SCALE");
      s && s->type != C3dType::kChar && s->NumElements() >= 1) {
    const auto ps = static_cast<float>(s->Number(0));
    if (std::isfinite(ps) && ps != 0.0f) {
      if (std::isfinite(header_scale) && (ps < 0) != (header_scale < 0)) {
        warn(
            fmt::format("POINT:SCALE = {} and header scale = {} disagree on the "
                        "data format; using POINT:SCALE",
                        ps, header_scale));
      }
      scale = ps;
    }
  }
  if (!std::isfinite(scale) || scale == 0.0f) {
    d.Fail(12, "POINT:SCALE",
           fmt::format("scale is {} (neither header nor POINT:SCALE "
                       "gives a usable value)",
                       scale));
  }
  c3d.integer_data = scale > 0;

  // Frame rate.
  double rate = header_rate;
  if (const C3dParameter* r = point_param("RATE");
      r && r->type != C3dType::kChar && r->NumElements() >= 1) {
    const double pr = r->Number(0);
    if (std::isfinite(pr) && pr > 0) {
      if (std::isfinite(header_rate) && header_rate > 0 &&
          std::fabs(pr - header_rate) > 1e-3 * pr) {
        warn(fmt::format("POINT:RATE = {} but header rate = {}; using POINT:RATE", pr,
                         header_rate));
      }
      rate = pr;
    }
  }
  if (!std::isfinite(rate) || rate <= 0) {
    warn(fmt::format("no usable frame rate (header {}); set to 0", header_rate));
    rate = 0.0;
  }

  // Units.
  double mm_per_unit = 1.0;
  {
    std::string units;
    if (const C3dParameter* u = point_param("UNITS"); u && u->type == C3dType::kChar) {
      std::vector<std::string> s = u->Strings();
      if (!s.empty()) units = s[0];
    }
    const std::string lower = [&] {
      std::string l = units;
      for (char& c : l)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      return l;
    }();
    if (lower == "mm" || lower == "millimeters" || lower == "millimetres") {
      mm_per_unit = 1.0;
    } else if (lower == "m" || lower == "meters" || lower == "metres") {
      mm_per_unit = 1000.0;
    } else if (lower == "cm" || lower == "centimeters" || lower == "centimetres") {
      mm_per_unit = 10.0;
    } else if (lower.empty()) {
      warn("no POINT:UNITS; assuming mm");
    } else {
      d.Fail(param_start, "POINT:UNITS",
             fmt::format("unknown length unit '{}' (mm, cm or m)", units));
    }
    c3d.units = units.empty() ? "mm" : units;
  }
  c3d.residual_scale_mm = static_cast<float>(std::fabs(scale) * mm_per_unit);

  // Data start: the header word; POINT:DATA_START = 0 (PhoeniX files) or a
  // disagreement is a known defect.
  size_t data_block = header_data_start;
  if (const C3dParameter* ds = point_param("DATA_START");
      ds && ds->type != C3dType::kChar && ds->NumElements() >= 1) {
    const auto pds = static_cast<size_t>(CountParameter(ds).value_or(0));
    if (pds == 0) {
      warn("POINT:DATA_START is 0; using header word 9");
    } else if (pds != data_block) {
      if (data_block <= param_block) {
        warn(
            fmt::format("header data start {} is inside the parameters; using "
                        "POINT:DATA_START = {}",
                        data_block, pds));
        data_block = pds;
      } else {
        warn(fmt::format("POINT:DATA_START = {} but header word 9 = {}; using the header",
                         pds, data_block));
      }
    }
  }
  if (data_block <= param_block) {
    d.Fail(16, "header word 9 (data start)",
           fmt::format("data start block {} is not after the parameter block {}",
                       data_block, param_block));
  }
  const size_t data_offset = (data_block - 1) * kBlockBytes;

  // Frames: the >65535-frame conventions first, then POINT:FRAMES, then the
  // header's first/last words.
  int64_t first_frame = header_first;
  int64_t header_frames =
      header_last >= header_first ? header_last - header_first + 1 : 0;
  int64_t num_frames = header_frames;
  const C3dGroup* trial = c3d.FindGroup("TRIAL");
  const std::optional<int64_t> start_field =
      trial ? FieldParameter(trial->Find("ACTUAL_START_FIELD")) : std::nullopt;
  const std::optional<int64_t> end_field =
      trial ? FieldParameter(trial->Find("ACTUAL_END_FIELD")) : std::nullopt;
  std::optional<double> long_frames = CountParameter(point_param("LONG_FRAMES"));
  std::optional<double> param_frames = CountParameter(point_param("FRAMES"));
  if (start_field && end_field && *end_field >= *start_field && *start_field > 0 &&
      *end_field - *start_field + 1 > 65535) {
    first_frame = *start_field;
    num_frames = *end_field - *start_field + 1;
  } else if (long_frames && *long_frames > 65535) {
    num_frames = static_cast<int64_t>(*long_frames);
  } else if (param_frames && *param_frames > 0) {
    const auto pf = static_cast<int64_t>(*param_frames);
    if (pf != header_frames) {
      warn(
          fmt::format("POINT:FRAMES = {} but the header spans {} frames ({}..{}); "
                      "using POINT:FRAMES",
                      pf, header_frames, header_first, header_last));
    }
    num_frames = pf;
  }

  // Analog block: header word 3 values per frame; ANALOG:USED x rate ratio
  // when the header word is missing.
  int64_t analog_per_frame = header_analog;
  const C3dGroup* analog_group = c3d.FindGroup("ANALOG");
  bool analog_unsigned = false;
  if (analog_group) {
    const std::optional<double> used = CountParameter(analog_group->Find("USED"));
    double analog_rate = 0.0;
    if (const C3dParameter* ar = analog_group->Find("RATE");
        ar && ar->type != C3dType::kChar && ar->NumElements() >= 1) {
      analog_rate = ar->Number(0);
    }
    if (used && *used > 0 && *used <= 65535 && rate > 0 && std::isfinite(analog_rate) &&
        analog_rate > 0 && analog_rate / rate < 1e5) {
      const int64_t expected = static_cast<int64_t>(*used) *
                               static_cast<int64_t>(std::llround(analog_rate / rate));
      if (header_analog == 0 && expected > 0) {
        warn(
            fmt::format("header word 3 says no analog data, but ANALOG:USED x rate "
                        "ratio = {}; using that",
                        expected));
        analog_per_frame = expected;
      } else if (expected != header_analog) {
        warn(
            fmt::format("ANALOG:USED x rate ratio = {} but header word 3 = {}; using "
                        "the header",
                        expected, header_analog));
      }
    }
    if (const C3dParameter* fmt_p = analog_group->Find("FORMAT");
        fmt_p && fmt_p->type == C3dType::kChar) {
      std::vector<std::string> s = fmt_p->Strings();
      analog_unsigned = !s.empty() && EqualsIgnoreCase(s[0], "UNSIGNED");
    }
  }

  const size_t value_bytes = c3d.integer_data ? 2 : 4;
  const size_t frame_bytes =
      (4 * static_cast<size_t>(num_points) + static_cast<size_t>(analog_per_frame)) *
      value_bytes;
  if (data_offset > bytes.size()) {
    d.Fail(data_offset, "data", "data section starts after the end of the file");
  }
  const size_t available_bytes = bytes.size() - data_offset;
  if (frame_bytes > 0) {
    const int64_t available = static_cast<int64_t>(available_bytes / frame_bytes);
    if (num_frames > available) {
      if (header_frames <= available && header_frames > 0 &&
          header_frames != num_frames) {
        warn(
            fmt::format("the parameters announce {} frames but the file holds {}; "
                        "using the header's {}",
                        num_frames, available, header_frames));
        num_frames = header_frames;
      } else {
        d.Fail(data_offset + static_cast<size_t>(available) * frame_bytes, "data",
               fmt::format("file is truncated: {} frames of {} bytes announced, only "
                           "{} present",
                           num_frames, frame_bytes, available));
      }
    }
  }
  if (num_frames > std::numeric_limits<int>::max() / std::max(1, num_points)) {
    d.Fail(data_offset, "frames", fmt::format("implausible frame count {}", num_frames));
  }

  // Labels and descriptions.
  MarkerTrajectories& t = c3d.trajectories;
  std::vector<std::string> labels = ConcatenatedStrings(point, "LABELS");
  std::vector<std::string> descriptions = ConcatenatedStrings(point, "DESCRIPTIONS");
  if (static_cast<int>(labels.size()) < num_points) {
    if (num_points > 0) {
      warn(fmt::format("{} labels for {} points; the rest are named M<n>", labels.size(),
                       num_points));
    }
    for (int i = static_cast<int>(labels.size()); i < num_points; ++i) {
      labels.push_back(fmt::format("M{:03d}", i + 1));
    }
  }
  labels.resize(static_cast<size_t>(num_points));
  descriptions.resize(static_cast<size_t>(num_points));
  t.labels = std::move(labels);
  t.frame_rate_hz = rate;
  t.first_frame = static_cast<int>(std::min<int64_t>(first_frame, 1 << 30));
  t.Resize(static_cast<int>(num_frames));
  t.descriptions = std::move(descriptions);

  c3d.analog_values_per_frame = static_cast<int>(analog_per_frame);
  c3d.analog.resize(static_cast<size_t>(num_frames) *
                    static_cast<size_t>(analog_per_frame));
  const uint8_t* base = d.data() + data_offset;
  const double position_scale = c3d.integer_data ? scale * mm_per_unit : mm_per_unit;
  size_t non_finite = 0;
  for (int64_t f = 0; f < num_frames; ++f) {
    const uint8_t* frame = base + static_cast<size_t>(f) * frame_bytes;
    for (int m = 0; m < num_points; ++m) {
      const size_t idx = t.Index(static_cast<int>(f), m);
      double xyz[3];
      int word = 0;
      bool finite = true;
      if (c3d.integer_data) {
        const uint8_t* p = frame + static_cast<size_t>(m) * 8;
        for (int k = 0; k < 3; ++k) {
          xyz[k] = static_cast<int16_t>(d.U16Unchecked(p + 2 * k));
        }
        word = static_cast<int16_t>(d.U16Unchecked(p + 6));
      } else {
        const uint8_t* p = frame + static_cast<size_t>(m) * 16;
        for (int k = 0; k < 3; ++k) {
          xyz[k] = d.F32Unchecked(p + 4 * k);
          finite = finite && std::isfinite(xyz[k]);
        }
        const float w = d.F32Unchecked(p + 12);
        if (!std::isfinite(w)) {
          finite = false;
        } else if (w < 0) {
          word = -1;
        } else {
          word = w >= 32767.0f ? 32767 : static_cast<int>(std::lround(w));
        }
      }
      const Eigen::Vector3d position_mm =
          Eigen::Vector3d(xyz[0], xyz[1], xyz[2]) * position_scale;
      // A coordinate beyond a million kilometres is garbage, not a marker.
      finite = finite && position_mm.cwiseAbs().maxCoeff() < kMaxCoordinateMm;
      if (!finite) ++non_finite;
      const bool all_zero = xyz[0] == 0 && xyz[1] == 0 && xyz[2] == 0;
      if (!finite || word < 0 || all_zero) continue;  // Resize left it invalid
      t.valid[idx] = 1;
      t.positions_mm[idx] = position_mm;
      t.residuals[idx] = static_cast<float>(word & 0xff) * c3d.residual_scale_mm;
      t.camera_masks[idx] = static_cast<uint8_t>((word >> 8) & 0x7f);
    }
    const uint8_t* a = frame + 4 * static_cast<size_t>(num_points) * value_bytes;
    float* out = c3d.analog.data() + static_cast<size_t>(f) * analog_per_frame;
    for (int64_t i = 0; i < analog_per_frame; ++i) {
      if (c3d.integer_data) {
        const uint16_t v = d.U16Unchecked(a + 2 * i);
        out[i] = analog_unsigned ? static_cast<float>(v)
                                 : static_cast<float>(static_cast<int16_t>(v));
      } else {
        out[i] = d.F32Unchecked(a + 4 * i);
      }
    }
  }
  if (non_finite > 0) {
    warn(
        fmt::format("{} point samples hold NaN, infinite or absurd (> 1e12 mm) "
                    "coordinates; read as invalid",
                    non_finite));
  }
  for (const std::string& w : c3d.warnings) VLOG(1) << file << ": " << w;
  return c3d;
}

C3dFile ReadC3dFile(const std::filesystem::path& path) {
  const std::string bytes = ReadFileToString(path);
  return ParseC3d(bytes, path.string());
}

MarkerTrajectories ReadC3d(const std::filesystem::path& path) {
  return ReadC3dFile(path).trajectories;
}

namespace {

constexpr int kMaxStringsPerParameter = 255;

// Splits strings into NAME, NAME2, ... parameters of at most 255 each.
void SetSplitStrings(C3dGroup* group, const std::string& name,
                     const std::vector<std::string>& strings,
                     const std::string& description) {
  for (int i = 1; i < 100; ++i) {
    group->Remove(i == 1 ? name : fmt::format("{}{}", name, i));
  }
  const size_t n = strings.size();
  size_t part = 0;
  for (size_t begin = 0; begin < n || (n == 0 && part == 0);
       begin += kMaxStringsPerParameter) {
    const size_t end = std::min(n, begin + kMaxStringsPerParameter);
    std::vector<std::string> chunk(strings.begin() + static_cast<std::ptrdiff_t>(begin),
                                   strings.begin() + static_cast<std::ptrdiff_t>(end));
    const std::string key = part == 0 ? name : fmt::format("{}{}", name, part + 1);
    group->Set(C3dParameter::FromStrings(key, chunk, description));
    ++part;
    if (n == 0) break;
  }
}

C3dGroup* FindGroupIn(std::vector<C3dGroup>* groups, std::string_view name) {
  for (C3dGroup& g : *groups) {
    if (EqualsIgnoreCase(g.name, name)) return &g;
  }
  return nullptr;
}

C3dGroup& EnsureGroup(std::vector<C3dGroup>* groups, const std::string& name,
                      const std::string& description) {
  for (C3dGroup& g : *groups) {
    if (EqualsIgnoreCase(g.name, name)) return g;
  }
  int id = 1;
  for (const C3dGroup& g : *groups) id = std::max(id, g.id + 1);
  C3dGroup g;
  g.id = id;
  g.name = name;
  g.description = description;
  groups->push_back(std::move(g));
  return groups->back();
}

void AppendRecordHeader(std::string* out, const std::string& name, bool locked,
                        int signed_id) {
  const size_t n = std::min<size_t>(name.size(), 127);
  const int nchars = locked ? -static_cast<int>(n) : static_cast<int>(n);
  out->push_back(static_cast<char>(static_cast<int8_t>(nchars)));
  out->push_back(static_cast<char>(static_cast<int8_t>(signed_id)));
  out->append(name, 0, n);
}

void AppendU16(std::string* out, uint16_t v) {
  out->push_back(static_cast<char>(v & 0xff));
  out->push_back(static_cast<char>(v >> 8));
}

void PutU16(std::string* out, size_t at, uint16_t v) {
  (*out)[at] = static_cast<char>(v & 0xff);
  (*out)[at + 1] = static_cast<char>(v >> 8);
}

void PutF32(std::string* out, size_t at, float f) {
  const uint32_t bits = BitsFromFloat(f);
  for (int i = 0; i < 4; ++i) (*out)[at + i] = static_cast<char>(bits >> (8 * i));
}

}  // namespace

std::string SerializeC3d(const C3dFile& c3d) {
  const MarkerTrajectories& t = c3d.trajectories;
  const int num_points = t.NumMarkers();
  const int num_frames = t.num_frames;
  const size_t num_samples =
      static_cast<size_t>(std::max(num_frames, 0)) * static_cast<size_t>(num_points);
  if (num_frames < 0 || t.positions_mm.size() != num_samples ||
      t.valid.size() != num_samples) {
    throw InputError(
        "", 0, "trajectories",
        fmt::format("{} frames x {} markers but {} positions and {} "
                    "validity flags",
                    num_frames, num_points, t.positions_mm.size(), t.valid.size()));
  }
  if (num_points > 65535) {
    throw InputError(
        "", 0, "POINT:USED",
        fmt::format("{} points do not fit a C3D file (max 65535)", num_points));
  }
  const bool analog_ok =
      c3d.analog_values_per_frame > 0 &&
      c3d.analog.size() == static_cast<size_t>(num_frames) *
                               static_cast<size_t>(c3d.analog_values_per_frame);
  const int analog_per_frame = analog_ok ? c3d.analog_values_per_frame : 0;
  const float residual_scale =
      std::isfinite(c3d.residual_scale_mm) && c3d.residual_scale_mm > 0
          ? c3d.residual_scale_mm
          : 0.1f;
  const int first_frame = t.first_frame >= 1 ? t.first_frame : 1;
  const int64_t last_frame = static_cast<int64_t>(first_frame) + num_frames - 1;
  const bool long_file = num_frames > 65535 || last_frame > 65535;

  std::vector<C3dGroup> groups = c3d.groups;
  // Make every group first: EnsureGroup may grow the vector.
  EnsureGroup(&groups, "POINT", "3-D point parameters");
  EnsureGroup(&groups, "ANALOG", "Analog parameters");
  const bool had_trial = std::any_of(groups.begin(), groups.end(), [](const C3dGroup& g) {
    return EqualsIgnoreCase(g.name, "TRIAL");
  });
  if (long_file || had_trial) EnsureGroup(&groups, "TRIAL", "Trial parameters");
  C3dGroup& point = EnsureGroup(&groups, "POINT", "");
  C3dGroup& analog = EnsureGroup(&groups, "ANALOG", "");

  point.Set(C3dParameter::FromInt16s("USED", {num_points}, true, "Number of points"));
  point.Set(C3dParameter::FromFloats("SCALE", {-residual_scale}, true,
                                     "Negative: float data; residual unit"));
  point.Set(C3dParameter::FromFloats("RATE", {static_cast<float>(t.frame_rate_hz)}, true,
                                     "Frame rate, Hz"));
  point.Set(C3dParameter::FromString("UNITS", "mm", "Length unit"));
  if (num_frames <= 65535) {
    point.Set(C3dParameter::FromInt16s("FRAMES", {num_frames}, true, "Number of frames"));
  } else {
    point.Set(C3dParameter::FromFloats("FRAMES", {static_cast<float>(num_frames)}, true,
                                       "Number of frames"));
  }
  if (long_file || point.Find("LONG_FRAMES")) {
    point.Set(C3dParameter::FromFloats("LONG_FRAMES", {static_cast<float>(num_frames)},
                                       true, "Number of frames"));
  }
  std::vector<std::string> descriptions = t.descriptions;
  descriptions.resize(t.labels.size());
  SetSplitStrings(&point, "LABELS", t.labels, "Point labels");
  SetSplitStrings(&point, "DESCRIPTIONS", descriptions, "Point descriptions");
  point.Set(C3dParameter::FromInt16s("DATA_START", {0}, true, "Data start block"));

  int analog_channels = 0;
  if (!analog_ok) {
    analog.Set(C3dParameter::FromInt16s("USED", {0}, true, "Number of analog channels"));
  } else if (const C3dParameter* used = analog.Find("USED")) {
    analog_channels = static_cast<int>(CountParameter(used).value_or(0));
  }
  if (!analog.Find("RATE")) {
    analog.Set(C3dParameter::FromFloats("RATE", {static_cast<float>(t.frame_rate_hz)},
                                        true, "Analog rate, Hz"));
  }
  if (C3dGroup* trial = FindGroupIn(&groups, "TRIAL")) {
    const auto lo = [](int64_t v) { return static_cast<int>(v & 0xffff); };
    const auto hi = [](int64_t v) { return static_cast<int>((v >> 16) & 0xffff); };
    trial->Set(C3dParameter::FromInt16s("ACTUAL_START_FIELD",
                                        {lo(first_frame), hi(first_frame)}, false,
                                        "First frame (low, high word)"));
    trial->Set(C3dParameter::FromInt16s("ACTUAL_END_FIELD",
                                        {lo(last_frame), hi(last_frame)}, false,
                                        "Last frame (low, high word)"));
  }

  // Parameter records. POINT:DATA_START is patched once the size is known.
  std::string params(4, '\0');
  params[0] = 1;
  params[1] = static_cast<char>(kHeaderKey);
  params[3] = static_cast<char>(C3dProcessor::kIntel);
  size_t data_start_at = 0;
  size_t last_offset_at = 0;
  for (const C3dGroup& g : groups) {
    const int gid = std::clamp(g.id, 1, 127);
    AppendRecordHeader(&params, g.name, g.locked, -gid);
    last_offset_at = params.size();
    const std::string gdesc = g.description.substr(0, 255);
    AppendU16(&params, static_cast<uint16_t>(2 + 1 + gdesc.size()));
    params.push_back(static_cast<char>(gdesc.size()));
    params += gdesc;
    for (const C3dParameter& p : g.parameters) {
      if (p.dimensions.size() > 7 || p.data.size() > 60000 ||
          p.data.size() !=
              p.NumElements() * static_cast<size_t>(std::abs(static_cast<int>(p.type)))) {
        LOG(WARNING) << "C3D writer: parameter " << g.name << ":" << p.name
                     << " cannot be encoded; dropped";
        continue;
      }
      AppendRecordHeader(&params, p.name, p.locked, gid);
      last_offset_at = params.size();
      const std::string pdesc = p.description.substr(0, 255);
      const size_t body = 1 + 1 + p.dimensions.size() + p.data.size() + 1 + pdesc.size();
      AppendU16(&params, static_cast<uint16_t>(2 + body));
      params.push_back(static_cast<char>(p.type));
      params.push_back(static_cast<char>(p.dimensions.size()));
      for (int dim : p.dimensions) params.push_back(static_cast<char>(dim & 0xff));
      if (EqualsIgnoreCase(g.name, "POINT") && EqualsIgnoreCase(p.name, "DATA_START")) {
        data_start_at = params.size();
      }
      params.append(reinterpret_cast<const char*>(p.data.data()), p.data.size());
      params.push_back(static_cast<char>(pdesc.size()));
      params += pdesc;
    }
  }
  if (last_offset_at > 0) PutU16(&params, last_offset_at, 0);
  params.push_back('\0');
  params.push_back('\0');
  const size_t param_blocks = (params.size() + kBlockBytes - 1) / kBlockBytes;
  if (param_blocks > 255) {
    throw InputError(
        "", 0, "parameters",
        fmt::format("parameter section needs {} blocks (max 255)", param_blocks));
  }
  params.resize(param_blocks * kBlockBytes, '\0');
  params[2] = static_cast<char>(param_blocks);
  const size_t data_block = 2 + param_blocks;
  if (data_block > 65535) {
    throw InputError("", 0, "POINT:DATA_START", "data start block exceeds 65535");
  }
  PutU16(&params, data_start_at, static_cast<uint16_t>(data_block));

  std::string header(kBlockBytes, '\0');
  header[0] = 2;
  header[1] = static_cast<char>(kHeaderKey);
  PutU16(&header, 2, static_cast<uint16_t>(num_points));
  PutU16(&header, 4, static_cast<uint16_t>(analog_per_frame));
  PutU16(&header, 6, static_cast<uint16_t>(std::min(first_frame, 65535)));
  PutU16(&header, 8, static_cast<uint16_t>(std::min<int64_t>(last_frame, 65535)));
  PutU16(&header, 10, 10);  // maximum interpolation gap, frames
  PutF32(&header, 12, -residual_scale);
  PutU16(&header, 16, static_cast<uint16_t>(data_block));
  const int samples_per_channel =
      analog_channels > 0 && analog_per_frame % analog_channels == 0
          ? analog_per_frame / analog_channels
          : 0;
  PutU16(&header, 18, static_cast<uint16_t>(samples_per_channel));
  PutF32(&header, 20, static_cast<float>(t.frame_rate_hz));
  PutU16(&header, 294, 12345);  // key: 4-character event labels

  const size_t frame_bytes =
      (4 * static_cast<size_t>(num_points) + static_cast<size_t>(analog_per_frame)) * 4;
  std::string out;
  out.reserve(header.size() + params.size() + frame_bytes * num_frames + kBlockBytes);
  out += header;
  out += params;
  std::string frame(frame_bytes, '\0');
  for (int f = 0; f < num_frames; ++f) {
    for (int m = 0; m < num_points; ++m) {
      const size_t idx = t.Index(f, m);
      const size_t at = static_cast<size_t>(m) * 16;
      const Eigen::Vector3d& p = t.positions_mm[idx];
      const bool representable =
          p.allFinite() && p.cwiseAbs().maxCoeff() < std::numeric_limits<float>::max();
      if (!t.valid[idx] || !representable) {
        PutF32(&frame, at, 0.0f);
        PutF32(&frame, at + 4, 0.0f);
        PutF32(&frame, at + 8, 0.0f);
        PutF32(&frame, at + 12, -1.0f);
        continue;
      }
      for (int k = 0; k < 3; ++k) PutF32(&frame, at + 4 * k, static_cast<float>(p[k]));
      const float r = idx < t.residuals.size() ? t.residuals[idx] : 0.0f;
      const long byte = std::isfinite(r) && r > 0
                            ? std::lround(std::min(r / residual_scale, 255.0f))
                            : 0L;
      const int mask = idx < t.camera_masks.size() ? (t.camera_masks[idx] & 0x7f) : 0;
      PutF32(&frame, at + 12, static_cast<float>((mask << 8) | byte));
    }
    const size_t analog_at = 16 * static_cast<size_t>(num_points);
    for (int i = 0; i < analog_per_frame; ++i) {
      PutF32(&frame, analog_at + 4 * static_cast<size_t>(i),
             c3d.analog[static_cast<size_t>(f) * analog_per_frame + i]);
    }
    out += frame;
  }
  out.resize((out.size() + kBlockBytes - 1) / kBlockBytes * kBlockBytes, '\0');
  return out;
}

void WriteC3dFile(const std::filesystem::path& path, const C3dFile& c3d) {
  std::string bytes;
  try {
    bytes = SerializeC3d(c3d);
  } catch (const InputError& e) {
    throw InputError(path.string(), 0, "", e.what());
  }
  WriteFileAtomically(path, bytes);
}

C3dFile C3dFileFromTrajectories(const MarkerTrajectories& trajectories) {
  C3dFile c3d;
  c3d.trajectories = trajectories;
  float max_residual = 0.0f;
  for (size_t i = 0; i < trajectories.residuals.size(); ++i) {
    if (i < trajectories.valid.size() && trajectories.valid[i] &&
        std::isfinite(trajectories.residuals[i])) {
      max_residual = std::max(max_residual, trajectories.residuals[i]);
    }
  }
  // The finest residual step that still holds the largest residual in a byte.
  c3d.residual_scale_mm = max_residual > 0 ? max_residual / 255.0f : 0.1f;
  return c3d;
}

void WriteC3d(const std::filesystem::path& path, const MarkerTrajectories& trajectories) {
  WriteC3dFile(path, C3dFileFromTrajectories(trajectories));
}

}  // namespace skeltrack
