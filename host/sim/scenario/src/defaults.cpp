// The default scenario (kept apart from the runner so the YAML reader's fuzz
// target builds without the file writers).
#include "gici/scenario/scenario.hpp"

namespace gici::scenario {

ScenarioConfig default_scenario() {
  ScenarioConfig c;
  // Corners at 5-7 m/s on 10-20 m radii (lateral acceleration 2.5 m/s^2 at most).
  c.trajectory.segments = {
      {.kind = SegmentKind::kStop, .duration_s = 20.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 10.0},
      {.kind = SegmentKind::kCruise, .distance_m = 150.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 5.0},
      {.kind = SegmentKind::kTurn, .angle_deg = 90.0, .radius_m = 12.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 12.0},
      {.kind = SegmentKind::kCruise, .distance_m = 300.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 6.0},
      {.kind = SegmentKind::kTurn, .angle_deg = -90.0, .radius_m = 15.0},
      {.kind = SegmentKind::kCruise, .distance_m = 100.0},
      {.kind = SegmentKind::kDecelerate},
      {.kind = SegmentKind::kStop, .duration_s = 15.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 7.0},
      {.kind = SegmentKind::kTurn, .angle_deg = 180.0, .radius_m = 20.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 11.0},
      {.kind = SegmentKind::kCruise, .distance_m = 250.0},
      {.kind = SegmentKind::kAccelerate, .speed_m_s = 5.0},
      {.kind = SegmentKind::kTurn, .angle_deg = -90.0, .radius_m = 10.0},
      {.kind = SegmentKind::kCruise, .duration_s = 20.0},
      {.kind = SegmentKind::kDecelerate},
      {.kind = SegmentKind::kStop, .duration_s = 20.0},
  };
  return c;
}

}  // namespace gici::scenario
