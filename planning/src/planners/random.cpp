// random: a floor for the others. Random reachable viewpoints looking into the sampling region.

#include "fruitcover/planning/planner_registry.hpp"
#include "fruitcover/planning/samplers.hpp"

#include <fmt/format.h>

namespace fruitcover::planning {
namespace {

class RandomPlanner : public PlannerPolicy {
 public:
  PlannerStep step(PlannerCore& core, RobotInterface& robot, ObservationSource& cameras) override {
    PlannerStep out;
    out.kind = ViewpointKind::Random;
    const Aabb& region = *core.params().global.sampling_region;
    const SamplingParams& s = core.params().global.sampling;
    const int attempts = core.params().random.attempts;
    Rng& rng = core.rng();
    const map::RoiMap& map = core.map();
    for (int attempt = 0; attempt < attempts; ++attempt) {
      const Vec3 target = rng.uniform3(region.min, region.max);
      const Vec3 direction = randomDirection(rng);
      const Vec3 eye = target + rng.uniform(s.min_distance, s.max_distance) * direction;
      map::Key key;
      if (!map.keyOf(eye, key) || map.knownSpace().get(key) == static_cast<std::uint8_t>(map::VoxelState::Occupied) ||
          !robot.inWorkspace(eye)) {
        continue;
      }
      const Pose pose = uprightView(eye, target);
      if (!robot.reachable(pose)) {
        continue;
      }
      const MotionResult motion = withoutThrowing([&] { return robot.moveTo(pose); });
      out.motion = motion;
      if (motion.ok) {
        out.moved = true;
        out.message = fmt::format("random viewpoint after {} draw(s)", attempt + 1);
        core.integrate(robot, cameras);
        out.camera = robot.cameraPose();
        return out;
      }
    }
    out.message = fmt::format("no random viewpoint reached in {} draws", attempts);
    out.camera = robot.cameraPose();
    return out;
  }
};

}  // namespace

PlannerInfo randomPlanner() {
  return {"random", "a floor: random reachable viewpoints looking into the sampling region", {"global_planner", "random"},
          false, [] { return std::make_unique<RandomPlanner>(); }};
}

}  // namespace fruitcover::planning
