#include "fruitcover/robot/workspace.hpp"

#include "fruitcover/core/constants.hpp"

#include "fruitcover/core/atomic_file.hpp"
#include "fruitcover/core/error.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <numbers>

namespace fruitcover::robot {
namespace {

constexpr char kMagic[8] = {'F', 'C', 'W', 'S', 'P', 'C', '0', '1'};

std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = 1469598103934665603ULL) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h = (h ^ p[i]) * 1099511628211ULL;
  }
  return h;
}

// Camera positions in the arm's DH base frame for joint 1 = 0 and joints 2–5 on the grid; NaN
// where the grid value lies outside the arm's limits.
std::vector<Vec3> armSamples(const UrKinematics& arm, double step) {
  const int n = static_cast<int>(std::round(2.0 * kPi / step));
  std::vector<Vec3> samples(static_cast<std::size_t>(n) * n * n * n);
  const Pose tool_from_camera = RobotModel::toolFromCamera();
  tbb::parallel_for(0, n, [&](int i2) {
    Joints6 q = Joints6::Zero();
    q[1] = -kPi + i2 * step;
    for (int i3 = 0; i3 < n; ++i3) {
      q[2] = -kPi + i3 * step;
      for (int i4 = 0; i4 < n; ++i4) {
        q[3] = -kPi + i4 * step;
        for (int i5 = 0; i5 < n; ++i5) {
          q[4] = -kPi + i5 * step;
          samples[static_cast<std::size_t>(((i2 * n + i3) * n + i4) * n + i5)] =
              arm.withinLimits(q) ? Vec3((arm.forward(q) * tool_from_camera).translation()) : Vec3::Constant(std::nan(""));
        }
      }
    }
  });
  return samples;
}

}  // namespace

Workspace Workspace::compute(const RobotModel& robot, double resolution, double step_rad) {
  if (!(resolution > 0.0) || !(step_rad > 0.0) || step_rad > kPi) {
    throw InputError(fmt::format("workspace: resolution ({}) and step ({}) must be > 0", resolution, step_rad));
  }
  const std::vector<Vec3> samples = armSamples(robot.arm(), step_rad);
  const int n1 = static_cast<int>(std::round(2.0 * kPi / step_rad));
  // Bounds: the arm's reach around its base, swept over the gantry box.
  double reach = 0.0;
  for (const Vec3& p : samples) {
    reach = p.allFinite() ? std::max(reach, p.norm()) : reach;
  }
  Configuration lo_config = robot.base().start;
  Configuration hi_config = robot.base().start;
  lo_config.head(robot.base().baseAxes()) = robot.base().travelLower();
  hi_config.head(robot.base().baseAxes()) = robot.base().travelUpper();
  const Vec3 base_lo = robot.worldFromArmBase(lo_config).translation();
  const Vec3 base_hi = robot.worldFromArmBase(hi_config).translation();
  Workspace ws;
  ws.resolution_ = resolution;
  ws.origin_ = ((base_lo.cwiseMin(base_hi).array() - reach - resolution) / resolution).floor().matrix() * resolution;
  const Vec3 top = base_lo.cwiseMax(base_hi).array() + reach + resolution;
  ws.cells_ = BitGrid3(((top - ws.origin_) / resolution).array().ceil().cast<int>().matrix());

  // The arm's set at the base's lowest corner, then swept over the travel (gantry).
  Workspace arm_set = ws;
  const Pose world_from_arm_base = robot.worldFromArmBase(lo_config);
  tbb::parallel_for(0, n1, [&](int i1) {
    const double q1 = -kPi + i1 * step_rad;
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(q1, Vec3::UnitZ()).toRotationMatrix();
    for (const Vec3& p : samples) {
      if (!p.allFinite()) {
        continue;
      }
      const Vec3 w = world_from_arm_base * (turn * p);
      const Eigen::Vector3i c = floorToCell((w - arm_set.origin_) / resolution);
      arm_set.cells_.setAtomic(c.x(), c.y(), c.z());
    }
  });
  if (robot.dof() == 6) {
    return arm_set;
  }
  const Eigen::Vector3i sweep = ((base_hi - base_lo).cwiseAbs() / resolution).array().ceil().cast<int>();
  const Eigen::Vector3i sign((base_hi - base_lo).x() >= 0 ? 1 : -1, (base_hi - base_lo).y() >= 0 ? 1 : -1,
                             (base_hi - base_lo).z() >= 0 ? 1 : -1);
  // Separable sweep: along x, then y, then z (a Minkowski sum with the travel box).
  Workspace current = arm_set;
  for (int axis = 0; axis < 3; ++axis) {
    Workspace next = current;
    tbb::parallel_for(0, ws.cells_.dims().z(), [&](int z) {
      for (int y = 0; y < ws.cells_.dims().y(); ++y) {
        for (int x = 0; x < ws.cells_.dims().x(); ++x) {
          if (!current.cells_.test(x, y, z)) {
            continue;
          }
          for (int k = 1; k <= sweep[axis]; ++k) {
            Eigen::Vector3i c(x, y, z);
            c[axis] += sign[axis] * k;
            next.cells_.setAtomic(c.x(), c.y(), c.z());
          }
        }
      }
    });
    current = std::move(next);
  }
  return current;
}

std::filesystem::path Workspace::defaultCacheDir() {
  if (const char* dir = std::getenv("FRUITCOVER_CACHE_DIR"); dir != nullptr && *dir != '\0') {
    return dir;
  }
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0') {
    return std::filesystem::path(xdg) / "fruitcover";
  }
  const char* home = std::getenv("HOME");
  return std::filesystem::path(home != nullptr ? home : "/tmp") / ".cache" / "fruitcover";
}

Workspace Workspace::loadOrCompute(const RobotModel& robot, double resolution, double step_rad,
                                   const std::filesystem::path& cache_dir) {
  const UrParams& a = robot.arm().params();
  const double key_values[] = {a.d1, a.a2, a.a3, a.d4, a.d5, a.d6, resolution, step_rad,
                               static_cast<double>(robot.dof())};
  std::uint64_t h = fnv1a(key_values, sizeof(key_values));
  h = fnv1a(robot.base().world_from_base_link.matrix().data(), 16 * sizeof(double), h);
  h = fnv1a(robot.base().gantry_lower.data(), 3 * sizeof(double), h);
  h = fnv1a(robot.base().gantry_upper.data(), 3 * sizeof(double), h);
  if (robot.base().type == BaseType::Rail) {
    h = fnv1a(robot.base().rail_origin.data(), 3 * sizeof(double), h);
    h = fnv1a(&robot.base().rail_length, sizeof(double), h);
  }
  h = fnv1a(a.lower.data(), 6 * sizeof(double), h);
  h = fnv1a(a.upper.data(), 6 * sizeof(double), h);
  const std::filesystem::path file =
      cache_dir / fmt::format("workspace-{}-{}-{:016x}.bin", a.name, robot.base().name(), h);
  std::error_code ec;
  if (std::filesystem::is_regular_file(file, ec)) {
    try {
      return load(file);
    } catch (const InputError&) {
      // A broken cache entry is recomputed and replaced.
    }
  }
  Workspace ws = compute(robot, resolution, step_rad);
  ws.save(file);
  return ws;
}

bool Workspace::contains(const Vec3& p) const {
  if (!p.allFinite()) {
    return false;
  }
  const Eigen::Vector3d c = ((p - origin_) / resolution_).array().floor();
  if ((c.array() < 0).any() || (c.array() >= cells_.dims().cast<double>().array()).any()) {
    return false;
  }
  return cells_.test(static_cast<int>(c.x()), static_cast<int>(c.y()), static_cast<int>(c.z()));
}

std::size_t Workspace::voxelCount() const { return cells_.count(); }

Aabb Workspace::bounds() const {
  Aabb box;
  box.extend(origin_);
  box.extend(origin_ + cells_.dims().cast<double>() * resolution_);
  return box;
}

void Workspace::save(const std::filesystem::path& path) const {
  std::string bytes(kMagic, sizeof(kMagic));
  const auto append = [&](const void* data, std::size_t n) { bytes.append(static_cast<const char*>(data), n); };
  append(&resolution_, sizeof(resolution_));
  append(origin_.data(), 3 * sizeof(double));
  append(cells_.dims().data(), 3 * sizeof(int));
  append(cells_.words().data(), cells_.words().size() * sizeof(std::uint64_t));
  writeFileAtomic(path, bytes);
}

Workspace Workspace::load(const std::filesystem::path& path) {
  const std::string bytes = readFile(path);
  constexpr std::size_t kHeader = sizeof(kMagic) + 4 * sizeof(double) + 3 * sizeof(int);
  if (bytes.size() < kHeader || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    throw InputError(fmt::format("{}: not a fruitcover workspace file", path.string()));
  }
  Workspace ws;
  std::size_t at = sizeof(kMagic);
  const auto read = [&](void* out, std::size_t n) {
    std::memcpy(out, bytes.data() + at, n);
    at += n;
  };
  read(&ws.resolution_, sizeof(double));
  read(ws.origin_.data(), 3 * sizeof(double));
  Eigen::Vector3i dims;
  read(dims.data(), 3 * sizeof(int));
  if (!(ws.resolution_ > 0.0) || (dims.array() <= 0).any() || dims.cast<double>().prod() > 1e10) {
    throw InputError(fmt::format("{}: corrupt workspace header", path.string()));
  }
  ws.cells_ = BitGrid3(dims);
  const std::size_t words = ws.cells_.words().size();
  if (bytes.size() != at + words * sizeof(std::uint64_t)) {
    throw InputError(fmt::format("{}: truncated workspace file", path.string()));
  }
  read(ws.cells_.words().data(), words * sizeof(std::uint64_t));
  return ws;
}

}  // namespace fruitcover::robot
