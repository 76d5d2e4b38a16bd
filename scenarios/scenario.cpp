#include "scenarios/scenario.h"

#include "scenarios/internal/yaml_archive.h"
#include "sim/dataset.h"
#include "sim/error.h"

namespace seatwin::scenarios {

namespace internal {
const char* EmbeddedDefaultScenario();  // generated from scenarios/default.yaml (embedded_default.cpp.in)
}  // namespace internal

Scenario LoadScenarioString(const std::string& yaml, const std::string& file, const std::filesystem::path& base_dir) {
  const YAML::Node root = internal::ParseYaml(yaml, file);
  internal::YamlReadArchive archive(file, base_dir);
  if (!root.IsMap())
    throw sim::InputError(archive.Where(root), "", "a mapping with schema_version and random_seed",
                          internal::DescribeNode(root));
  // mandatory keys first, so their absence is reported before anything else
  for (const char* key : {"schema_version", "random_seed"}) {
    if (!root[key].IsDefined())
      throw sim::InputError(archive.Where(root), key, "the mandatory key '" + std::string(key) + "'", "nothing");
  }
  Scenario s;
  archive.ReadRoot(root, &s);
  return s;
}

Scenario LoadScenarioFile(const std::filesystem::path& path) {
  const std::string text = sim::ReadFile(path);
  return LoadScenarioString(text, path.string(), path.parent_path());
}

std::string SaveScenario(const Scenario& scenario) {
  internal::YamlWriteArchive archive;
  Scenario copy = scenario;
  archive.WriteRoot(copy);
  return archive.str();
}

const char* DefaultScenarioYaml() { return internal::EmbeddedDefaultScenario(); }

Scenario DefaultScenario() { return LoadScenarioString(DefaultScenarioYaml(), "<embedded default scenario>", "."); }

}  // namespace seatwin::scenarios
