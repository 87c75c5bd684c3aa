// libFuzzer: the estimator-config TOML loader (sim/config/estimator_config_toml) takes any text
// without a crash or a hang: either an error that names the source ("cfg.toml:..." or
// "cfg.toml: ...") and leaves the configuration as it was, or a configuration the firmware's
// range checks accept, which writes out and loads back to the same text (the header's promise).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

#include "firmware/estimator/config.hpp"
#include "sim/config/estimator_config_toml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace busrange;
  const std::string text(reinterpret_cast<const char*>(data), size);
  estimator::EstimatorConfig config;
  const estimator::EstimatorConfig before = config;
  std::string error;
  if (!sim::parse_estimator_config_toml(text, "cfg.toml", config, error)) {
    if (error.rfind("cfg.toml", 0) != 0) std::abort();  // every error names the file
    std::ostringstream a, b;
    sim::write_estimator_config_toml(config, a);
    sim::write_estimator_config_toml(before, b);
    if (a.str() != b.str()) std::abort();  // a failed load changes nothing
    return 0;
  }
  if (estimator::first_invalid_config_field(config) != nullptr) std::abort();
  std::ostringstream once;
  sim::write_estimator_config_toml(config, once);
  estimator::EstimatorConfig again;
  if (!sim::parse_estimator_config_toml(once.str(), "again.toml", again, error)) std::abort();
  std::ostringstream twice;
  sim::write_estimator_config_toml(again, twice);
  if (once.str() != twice.str()) std::abort();
  return 0;
}
