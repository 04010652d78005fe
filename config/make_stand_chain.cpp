#include "config/make_stand_chain.hpp"

namespace calstand::config {

calibration::StandChain make_stand_chain(const StandConfig& config) {
  std::vector<calibration::StandAxisGeometry> axes;
  for (const auto& a : config.table.axes) axes.push_back({a.name, a.axis});
  const auto& b = config.stand.base;
  const auto& m = config.stand.mount;
  return calibration::StandChain(std::move(axes), {b.alpha_deg, b.beta_deg, b.gamma_deg},
                                 {m.alpha_deg, m.beta_deg, m.gamma_deg});
}

}  // namespace calstand::config
