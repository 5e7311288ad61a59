#include "core/skeleton/skeleton.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <toml++/toml.h>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "core/util/error.h"
#include "core/util/resources.h"

namespace skeltrack {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

int LineOf(const toml::node* node) {
  return node != nullptr ? static_cast<int>(node->source().begin.line) : 0;
}

// Reading helpers that throw InputError with file, line and field.
class TomlReader {
 public:
  explicit TomlReader(std::filesystem::path path) : path_(std::move(path)) {}

  toml::table Parse() const {
    try {
      return toml::parse_file(path_.string());
    } catch (const toml::parse_error& e) {
      throw InputError(path_.string(), static_cast<int>(e.source().begin.line), "",
                       std::string(e.description()));
    }
  }

  [[noreturn]] void Fail(const toml::node* node, const std::string& field,
                         const std::string& what) const {
    throw InputError(path_.string(), LineOf(node), field, what);
  }

  std::string String(const toml::table& table, const std::string& key,
                     const std::string& field) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) Fail(&table, field, "missing (a string is required)");
    const auto* value = node->as_string();
    if (value == nullptr) Fail(node, field, "must be a string");
    return value->get();
  }

  std::string OptionalString(const toml::table& table, const std::string& key,
                             const std::string& field) const {
    if (table.get(key) == nullptr) return "";
    return String(table, key, field);
  }

  double Number(const toml::node* node, const std::string& field) const {
    if (node == nullptr) Fail(nullptr, field, "missing (a number is required)");
    if (const auto* f = node->as_floating_point()) return f->get();
    if (const auto* i = node->as_integer()) return static_cast<double>(i->get());
    Fail(node, field, "must be a number");
  }

  double Number(const toml::table& table, const std::string& key,
                const std::string& field) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) Fail(&table, field, "missing (a number is required)");
    return Number(node, field);
  }

  Eigen::Vector3d Vector3(const toml::table& table, const std::string& key,
                          const std::string& field) const {
    const toml::node* node = table.get(key);
    if (node == nullptr)
      Fail(&table, field, "missing (an array of 3 numbers is required)");
    const auto* array = node->as_array();
    if (array == nullptr || array->size() != 3) {
      Fail(node, field, "must be an array of 3 numbers");
    }
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) v[k] = Number(array->get(k), field);
    return v;
  }

  const toml::array& Array(const toml::table& table, const std::string& key,
                           const std::string& field) const {
    const toml::node* node = table.get(key);
    if (node == nullptr) Fail(&table, field, "missing (an array is required)");
    const auto* array = node->as_array();
    if (array == nullptr) Fail(node, field, "must be an array");
    return *array;
  }

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

struct Ratio {
  double value = 0.0;
  std::string source;
};

std::map<std::string, Ratio> LoadRatios(const std::filesystem::path& path) {
  const TomlReader reader(path);
  const toml::table root = reader.Parse();
  const toml::node* ratios_node = root.get("ratios");
  if (ratios_node == nullptr || !ratios_node->is_table()) {
    reader.Fail(&root, "ratios", "missing [ratios] table");
  }
  std::map<std::string, Ratio> ratios;
  for (const auto& [key, node] : *ratios_node->as_table()) {
    const std::string name(key.str());
    const std::string field = "ratios." + name;
    const auto* entry = node.as_table();
    if (entry == nullptr)
      reader.Fail(&node, field, "must be { ratio = ..., source = ... }");
    Ratio r;
    r.value = reader.Number(*entry, "ratio", field + ".ratio");
    r.source = reader.OptionalString(*entry, "source", field + ".source");
    if (!(r.value > 0.0 && r.value < 1.0)) {
      reader.Fail(entry->get("ratio"), field + ".ratio", "must lie in (0, 1)");
    }
    ratios[name] = r;
  }
  return ratios;
}

// Parses "+x", "-y", "z" into axis index and sign.
bool ParseAxis(const std::string& text, int* axis, double* sign) {
  std::string t = text;
  *sign = 1.0;
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) {
    *sign = t[0] == '-' ? -1.0 : 1.0;
    t = t.substr(1);
  }
  if (t == "x")
    *axis = 0;
  else if (t == "y")
    *axis = 1;
  else if (t == "z")
    *axis = 2;
  else
    return false;
  return true;
}

}  // namespace

std::string ToString(SolidType type) {
  switch (type) {
    case SolidType::kNone:
      return "none";
    case SolidType::kCylinder:
      return "cylinder";
    case SolidType::kSphere:
      return "sphere";
  }
  return "none";
}

int SkeletonDefinition::FindJoint(const std::string& name) const {
  for (int j = 0; j < NumJoints(); ++j) {
    if (joints_[j].name == name) return j;
  }
  return -1;
}

int SkeletonDefinition::FindSegment(const std::string& name) const {
  for (int s = 0; s < NumSegments(); ++s) {
    if (segments_[s].name == name) return s;
  }
  return -1;
}

int SkeletonDefinition::FindEndSite(const std::string& name) const {
  for (int e = 0; e < NumEndSites(); ++e) {
    if (end_sites_[e].name == name) return e;
  }
  return -1;
}

int SkeletonDefinition::FindBone(const std::string& name) const {
  for (int b = 0; b < NumBones(); ++b) {
    if (bones_[b].name == name) return b;
  }
  return -1;
}

int SkeletonDefinition::FindDof(const std::string& qualified_name) const {
  for (int d = 0; d < num_dofs_; ++d) {
    if (DofName(d) == qualified_name) return d;
  }
  return -1;
}

std::string SkeletonDefinition::DofName(int index) const {
  static const char* const kRootNames[kNumRootDofs] = {"tx", "ty", "tz",
                                                       "rx", "ry", "rz"};
  if (index < kNumRootDofs) return fmt::format("root.{}", kRootNames[index]);
  for (const JointDefinition& joint : joints_) {
    const int k = index - joint.first_dof;
    if (k >= 0 && k < static_cast<int>(joint.dofs.size())) {
      return joint.name + "." + joint.dofs[k].name;
    }
  }
  return "";
}

bool SkeletonDefinition::IsAncestorOrSelf(int ancestor, int joint) const {
  for (int j = joint; j >= 0; j = joints_[j].parent) {
    if (j == ancestor) return true;
  }
  return false;
}

Eigen::VectorXd SkeletonDefinition::DefaultBoneLengths(double height_mm) const {
  Eigen::VectorXd lengths(NumBones());
  for (int b = 0; b < NumBones(); ++b) lengths[b] = bones_[b].height_ratio * height_mm;
  return lengths;
}

SkeletonDefinition SkeletonDefinition::Load(const std::filesystem::path& path) {
  const TomlReader reader(path);
  const toml::table root = reader.Parse();
  SkeletonDefinition s;
  const std::string format = reader.OptionalString(root, "format", "format");
  if (!format.empty() && format != "skeltrack-skeleton") {
    reader.Fail(root.get("format"), "format", "expected \"skeltrack-skeleton\"");
  }
  s.name_ = reader.OptionalString(root, "name", "name");
  if (root.get("default_height_mm") != nullptr) {
    s.default_height_mm_ = reader.Number(root, "default_height_mm", "default_height_mm");
    if (!(s.default_height_mm_ > 100.0 && s.default_height_mm_ < 3000.0)) {
      reader.Fail(root.get("default_height_mm"), "default_height_mm",
                  "must lie in (100, 3000) mm");
    }
  }
  const std::string ratios_file = reader.String(root, "anthropometry", "anthropometry");
  const std::filesystem::path ratios_path = path.parent_path() / ratios_file;
  if (!std::filesystem::exists(ratios_path)) {
    reader.Fail(root.get("anthropometry"), "anthropometry",
                "file not found: " + ratios_path.string());
  }
  const std::map<std::string, Ratio> ratios = LoadRatios(ratios_path);
  auto ratio_of =
      [&](const toml::table& t, const std::string& key,
          const std::string& field) -> const std::pair<const std::string, Ratio>& {
    const std::string name = reader.String(t, key, field);
    auto it = ratios.find(name);
    if (it == ratios.end()) {
      reader.Fail(t.get(key), field,
                  fmt::format("\"{}\" is not a key of {}", name, ratios_path.string()));
    }
    return *it;
  };

  // Joints.
  const toml::array& joints = reader.Array(root, "joints", "joints");
  int next_dof = kNumRootDofs;
  std::vector<std::string> segment_of_joint;
  for (size_t i = 0; i < joints.size(); ++i) {
    const std::string field = fmt::format("joints[{}]", i);
    const auto* t = joints.get(i)->as_table();
    if (t == nullptr) reader.Fail(joints.get(i), field, "must be a table");
    JointDefinition joint;
    joint.name = reader.String(*t, "name", field + ".name");
    if (s.FindJoint(joint.name) >= 0) {
      reader.Fail(t, field + ".name", "duplicate joint \"" + joint.name + "\"");
    }
    const std::string parent = reader.OptionalString(*t, "parent", field + ".parent");
    if (parent.empty()) {
      if (!s.joints_.empty()) {
        reader.Fail(t, field + ".parent",
                    "only the first joint (the root) has no parent");
      }
    } else {
      joint.parent = s.FindJoint(parent);
      if (joint.parent < 0) {
        reader.Fail(t->get("parent"), field + ".parent",
                    "\"" + parent + "\" is not a joint listed before this one");
      }
      const Eigen::Vector3d direction =
          reader.Vector3(*t, "direction", field + ".direction");
      if (direction.norm() < 1e-9) {
        reader.Fail(t->get("direction"), field + ".direction", "must not be zero");
      }
      joint.direction_in_parent = direction.normalized();
      const auto& [key, ratio] = ratio_of(*t, "length", field + ".length");
      BoneDefinition bone;
      bone.name = parent + "->" + joint.name;
      bone.parent_joint = joint.parent;
      bone.child_joint = static_cast<int>(s.joints_.size());
      bone.ratio_key = key;
      bone.height_ratio = ratio.value;
      bone.ratio_source = ratio.source;
      joint.bone = static_cast<int>(s.bones_.size());
      s.bones_.push_back(bone);
    }
    if (s.joints_.empty() && !parent.empty()) {
      reader.Fail(t, field + ".parent", "the first joint must be the root (no parent)");
    }
    joint.first_dof = next_dof;
    if (t->get("dofs") != nullptr) {
      const toml::array& dofs = reader.Array(*t, "dofs", field + ".dofs");
      bool used_axis[3] = {false, false, false};
      for (size_t k = 0; k < dofs.size(); ++k) {
        const std::string dfield = fmt::format("{}.dofs[{}]", field, k);
        const auto* dt = dofs.get(k)->as_table();
        if (dt == nullptr) reader.Fail(dofs.get(k), dfield, "must be a table");
        DofDefinition dof;
        dof.name = reader.String(*dt, "name", dfield + ".name");
        const std::string axis = reader.String(*dt, "axis", dfield + ".axis");
        if (!ParseAxis(axis, &dof.axis, &dof.sign)) {
          reader.Fail(dt->get("axis"), dfield + ".axis",
                      "\"" + axis + "\" is not one of x, y, z, +x, -x, ...");
        }
        if (used_axis[dof.axis]) {
          reader.Fail(dt->get("axis"), dfield + ".axis",
                      "each axis may appear once per joint (BVH needs it)");
        }
        used_axis[dof.axis] = true;
        const double min_deg = reader.Number(*dt, "min_deg", dfield + ".min_deg");
        const double max_deg = reader.Number(*dt, "max_deg", dfield + ".max_deg");
        if (!(min_deg <= 0.0 && max_deg >= 0.0 && min_deg < max_deg &&
              min_deg >= -360.0 && max_deg <= 360.0)) {
          reader.Fail(dt->get("min_deg"), dfield + ".min_deg",
                      "limits must satisfy -360 <= min_deg <= 0 <= max_deg <= 360, "
                      "min_deg < max_deg");
        }
        dof.min_rad = min_deg * kDegToRad;
        dof.max_rad = max_deg * kDegToRad;
        if (dt->get("tracking_margin_deg") != nullptr) {
          const double margin_deg =
              reader.Number(*dt, "tracking_margin_deg", dfield + ".tracking_margin_deg");
          if (!(margin_deg >= 0.0 && margin_deg <= 90.0)) {
            reader.Fail(dt->get("tracking_margin_deg"), dfield + ".tracking_margin_deg",
                        "must be within [0, 90] degrees");
          }
          dof.tracking_margin_rad = margin_deg * kDegToRad;
        }
        joint.dofs.push_back(dof);
      }
    }
    next_dof += static_cast<int>(joint.dofs.size());
    segment_of_joint.push_back(reader.OptionalString(*t, "segment", field + ".segment"));
    s.joints_.push_back(joint);
    if (s.joints_.size() > static_cast<size_t>(kMaxJoints)) {
      reader.Fail(t, field, fmt::format("more than {} joints", kMaxJoints));
    }
  }
  if (s.joints_.empty()) reader.Fail(&root, "joints", "at least one joint is required");
  s.num_dofs_ = next_dof;
  s.children_.assign(s.joints_.size(), {});
  for (int j = 1; j < s.NumJoints(); ++j) s.children_[s.joints_[j].parent].push_back(j);

  // End sites.
  if (root.get("end_sites") != nullptr) {
    const toml::array& ends = reader.Array(root, "end_sites", "end_sites");
    for (size_t i = 0; i < ends.size(); ++i) {
      const std::string field = fmt::format("end_sites[{}]", i);
      const auto* t = ends.get(i)->as_table();
      if (t == nullptr) reader.Fail(ends.get(i), field, "must be a table");
      EndSiteDefinition end;
      end.name = reader.String(*t, "name", field + ".name");
      if (s.FindEndSite(end.name) >= 0 || s.FindJoint(end.name) >= 0) {
        reader.Fail(t, field + ".name", "duplicate name \"" + end.name + "\"");
      }
      const std::string joint = reader.String(*t, "joint", field + ".joint");
      end.joint = s.FindJoint(joint);
      if (end.joint < 0) {
        reader.Fail(t->get("joint"), field + ".joint", "unknown joint \"" + joint + "\"");
      }
      const Eigen::Vector3d direction =
          reader.Vector3(*t, "direction", field + ".direction");
      if (direction.norm() < 1e-9) {
        reader.Fail(t->get("direction"), field + ".direction", "must not be zero");
      }
      end.direction_in_joint = direction.normalized();
      const auto& [key, ratio] = ratio_of(*t, "length", field + ".length");
      BoneDefinition bone;
      bone.name = joint + "->" + end.name;
      bone.parent_joint = end.joint;
      bone.end_site = static_cast<int>(s.end_sites_.size());
      bone.ratio_key = key;
      bone.height_ratio = ratio.value;
      bone.ratio_source = ratio.source;
      end.bone = static_cast<int>(s.bones_.size());
      s.bones_.push_back(bone);
      s.end_sites_.push_back(end);
    }
  }

  // Segments.
  auto point_of = [&](const toml::table& t, const std::string& key,
                      const std::string& field) {
    const std::string name = reader.String(t, key, field);
    const int j = s.FindJoint(name);
    if (j >= 0) return j;
    const int e = s.FindEndSite(name);
    if (e >= 0) return -1 - e;
    reader.Fail(t.get(key), field, "\"" + name + "\" is neither a joint nor an end site");
  };
  if (root.get("segments") != nullptr) {
    const toml::array& segments = reader.Array(root, "segments", "segments");
    for (size_t i = 0; i < segments.size(); ++i) {
      const std::string field = fmt::format("segments[{}]", i);
      const auto* t = segments.get(i)->as_table();
      if (t == nullptr) reader.Fail(segments.get(i), field, "must be a table");
      SegmentDefinition seg;
      seg.name = reader.String(*t, "name", field + ".name");
      if (s.FindSegment(seg.name) >= 0) {
        reader.Fail(t, field + ".name", "duplicate segment \"" + seg.name + "\"");
      }
      const std::string joint = reader.String(*t, "joint", field + ".joint");
      seg.joint = s.FindJoint(joint);
      if (seg.joint < 0) {
        reader.Fail(t->get("joint"), field + ".joint", "unknown joint \"" + joint + "\"");
      }
      const std::string solid = reader.OptionalString(*t, "solid", field + ".solid");
      if (solid.empty() || solid == "none") {
        seg.solid = SolidType::kNone;
      } else if (solid == "cylinder") {
        seg.solid = SolidType::kCylinder;
      } else if (solid == "sphere") {
        seg.solid = SolidType::kSphere;
      } else {
        reader.Fail(t->get("solid"), field + ".solid",
                    "\"" + solid + "\" is not one of none, cylinder, sphere");
      }
      if (seg.solid != SolidType::kNone) {
        seg.from_point = point_of(*t, "from", field + ".from");
        seg.to_point = point_of(*t, "to", field + ".to");
        seg.default_radius_ratio = ratio_of(*t, "radius", field + ".radius").second.value;
        if (t->get("center_fraction") != nullptr) {
          seg.center_fraction =
              reader.Number(*t, "center_fraction", field + ".center_fraction");
        }
      } else {
        seg.from_point = seg.joint;
        seg.to_point = seg.joint;
      }
      s.segments_.push_back(seg);
    }
  }
  // Joint -> segment: the named one, or a segment whose frame is that joint.
  for (int j = 0; j < s.NumJoints(); ++j) {
    if (!segment_of_joint[j].empty()) {
      s.joints_[j].segment = s.FindSegment(segment_of_joint[j]);
      if (s.joints_[j].segment < 0) {
        reader.Fail(nullptr, fmt::format("joints[{}].segment", j),
                    "unknown segment \"" + segment_of_joint[j] + "\"");
      }
    } else {
      for (int g = 0; g < s.NumSegments(); ++g) {
        if (s.segments_[g].joint == j) {
          s.joints_[j].segment = g;
          break;
        }
      }
    }
    if (s.joints_[j].segment < 0) {
      // A joint without a declared segment gets an implicit one without a solid.
      SegmentDefinition seg;
      seg.name = s.joints_[j].name;
      seg.joint = j;
      seg.from_point = j;
      seg.to_point = j;
      s.joints_[j].segment = s.NumSegments();
      s.segments_.push_back(seg);
    }
  }

  // Active joints with few observations.
  if (root.get("few_observation_active_joints") != nullptr) {
    const toml::array& active = reader.Array(root, "few_observation_active_joints",
                                             "few_observation_active_joints");
    for (size_t i = 0; i < active.size(); ++i) {
      const auto* name = active.get(i)->as_string();
      const int j = name != nullptr ? s.FindJoint(name->get()) : -1;
      if (j < 0) {
        reader.Fail(active.get(i), fmt::format("few_observation_active_joints[{}]", i),
                    "must name a joint");
      }
      s.few_observation_active_joints_.push_back(j);
    }
  } else {
    for (int j = 0; j < s.NumJoints(); ++j) s.few_observation_active_joints_.push_back(j);
  }

  s.dof_lower_ =
      Eigen::VectorXd::Constant(s.num_dofs_, -std::numeric_limits<double>::infinity());
  s.dof_upper_ =
      Eigen::VectorXd::Constant(s.num_dofs_, std::numeric_limits<double>::infinity());
  for (const JointDefinition& joint : s.joints_) {
    for (size_t k = 0; k < joint.dofs.size(); ++k) {
      s.dof_lower_[joint.first_dof + static_cast<int>(k)] = joint.dofs[k].min_rad;
      s.dof_upper_[joint.first_dof + static_cast<int>(k)] = joint.dofs[k].max_rad;
    }
  }
  return s;
}

SkeletonDefinition LoadSkeleton(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) {
    throw InputError(path.string(), 0, "", "file not found");
  }
  return SkeletonDefinition::Load(path);
}

const SkeletonDefinition& DefaultSkeleton() {
  static const SkeletonDefinition skeleton =
      LoadSkeleton(ResourceDir() / "skeleton" / "default_skeleton.toml");
  return skeleton;
}

Eigen::VectorXd RestDofs(const SkeletonDefinition& skeleton) {
  return Eigen::VectorXd::Zero(skeleton.NumDofs());
}

SkeletonDefinition SkeletonDefinition::WithTrackingMargins() const {
  SkeletonDefinition widened = *this;
  for (JointDefinition& joint : widened.joints_) {
    for (size_t k = 0; k < joint.dofs.size(); ++k) {
      DofDefinition& dof = joint.dofs[k];
      dof.min_rad -= dof.tracking_margin_rad;
      dof.max_rad += dof.tracking_margin_rad;
      dof.tracking_margin_rad = 0.0;
      widened.dof_lower_[joint.first_dof + static_cast<int>(k)] = dof.min_rad;
      widened.dof_upper_[joint.first_dof + static_cast<int>(k)] = dof.max_rad;
    }
  }
  return widened;
}

Eigen::VectorXd ClampToLimits(const SkeletonDefinition& skeleton,
                              const Eigen::VectorXd& dofs) {
  CHECK_EQ(dofs.size(), skeleton.NumDofs());
  return dofs.cwiseMax(skeleton.DofLowerBounds()).cwiseMin(skeleton.DofUpperBounds());
}

}  // namespace skeltrack
