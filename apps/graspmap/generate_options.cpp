#include "generate_options.hpp"

namespace graspmap::app {

void addGenerateOverrides(CLI::App* c, GenerateOverrides& o, bool with_threads, const std::string& suffix) {
  c->add_option("--sigma", o.sigma, "Voxel edge (m)" + suffix);
  c->add_option("--orientations", o.orientations, "Hand orientations per voxel" + suffix);
  c->add_option("--mu", o.mu, "Coulomb friction coefficient" + suffix);
  c->add_option("--fingers", o.fingers, "Participating fingers, e.g. thumb,index,middle" + suffix);
  if (with_threads) c->add_option("--threads", o.threads, "Worker threads (0: all cores)" + suffix);
  c->add_option("--search", o.search,
                "Prototype search: fast (default) or exhaustive (every combination of takeable candidates: the "
                "oracle, slow)" + suffix);
}

}  // namespace graspmap::app
