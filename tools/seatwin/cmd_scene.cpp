// Commands of the scene family (registered from main.cpp):
//   seatwin scene list
//   seatwin scene export NAME|SCENARIO.yaml|FILE.glb --out FILE.glb [--seed N]
//   seatwin scene preview NAME|SCENARIO.yaml|FILE.glb --out FILE.png [--exr FILE.exr] [--width W] [--height H]
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "render/image_io.h"
#include "render/preview.h"
#include "render/ray_scene.h"
#include "scenarios/scenario.h"
#include "scenes/gltf_io.h"
#include "scenes/scene_utils.h"
#include "scenes/world_config.h"
#include "sim/diagnostics.h"
#include "sim/error.h"
#include "tools/seatwin/command.h"

namespace seatwin::tools {
namespace {

// NAME of a built-in world, a SCENARIO.yaml (its world: section, its random_seed, glTF paths relative to
// the file), or a .glb/.gltf file
scenes::Scene LoadWorld(const std::string& name_or_file, std::uint64_t seed, sim::Diagnostics* diagnostics) {
  if (name_or_file.ends_with(".yaml") || name_or_file.ends_with(".yml")) {
    const scenarios::Scenario scenario = scenarios::LoadScenarioFile(name_or_file);
    return scenes::BuildWorld(scenario.world, scenario.random_seed, scenarios::ScenarioBaseDir(name_or_file).string(),
                              diagnostics);
  }
  if (name_or_file.ends_with(".glb") || name_or_file.ends_with(".gltf"))
    return scenes::ImportGltf(name_or_file, diagnostics);
  return scenes::BuildWorld(scenes::BuiltinWorld(name_or_file), seed, "", diagnostics);
}

void PrintWarnings(const sim::Diagnostics& d) {
  for (const auto& [kind, count] : d.Counts())
    std::fprintf(stderr, "warning: %s ×%lld\n", kind.c_str(), static_cast<long long>(count));
}

}  // namespace

void RegisterSceneCommands(CLI::App& app, CLI::App& /*bench*/, CommandContext& /*ctx*/) {
  CLI::App* scene = app.add_subcommand("scene", "Built-in worlds: list, export to glTF, preview images");
  scene->require_subcommand(1);

  // list
  CLI::App* list = scene->add_subcommand("list", "List the built-in worlds");
  list->callback([] {
    for (const std::string& n : scenes::BuiltinWorldNames()) std::printf("%s\n", n.c_str());
  });

  // export
  auto export_name = std::make_shared<std::string>();
  auto export_out = std::make_shared<std::string>();
  auto export_seed = std::make_shared<std::uint64_t>(1);
  CLI::App* exp = scene->add_subcommand("export", "Write a world as a binary glTF (.glb)");
  exp->add_option("name", *export_name,
                  "Built-in world name, SCENARIO.yaml (its world: and random_seed), or a .glb/.gltf")
      ->required();
  exp->add_option("--out", *export_out, "Output .glb file")->required();
  exp->add_option("--seed", *export_seed, "Generator seed (built-in worlds)");
  exp->callback([export_name, export_out, export_seed] {
    sim::Diagnostics diagnostics;
    const scenes::Scene s = LoadWorld(*export_name, *export_seed, &diagnostics);
    scenes::ExportGlb(s, *export_out);
    std::printf("%s: %zu objects, %zu triangles -> %s\n", export_name->c_str(), s.objects.size(),
                scenes::TriangleCount(s), export_out->c_str());
    PrintWarnings(diagnostics);
  });

  // preview
  struct PreviewArgs {
    std::string name, out, exr, focus;
    int width = 480, height = 320;
    std::uint64_t seed = 1;
  };
  auto pa = std::make_shared<PreviewArgs>();
  CLI::App* prev = scene->add_subcommand("preview", "Render a world with a pinhole camera in air");
  prev->add_option("name", pa->name, "Built-in world name, SCENARIO.yaml (its world: and random_seed), or a .glb/.gltf")
      ->required();
  prev->add_option("--out", pa->out, "Shaded image (.png, .jpg, …)")->required();
  prev->add_option("--exr", pa->exr, "Also write depth/normal/object-id layers to this OpenEXR file");
  prev->add_option("--width", pa->width, "Image width, pixels")->check(CLI::Range(8, 8192));
  prev->add_option("--height", pa->height, "Image height, pixels")->check(CLI::Range(8, 8192));
  prev->add_option("--seed", pa->seed, "Generator seed (built-in worlds)");
  prev->add_option("--focus", pa->focus,
                   "Frame only the objects whose name contains this text (default for 'tank': the test objects)");
  prev->callback([pa] {
    sim::Diagnostics diagnostics;
    scenes::Scene s = LoadWorld(pa->name, pa->seed, &diagnostics);
    // the objects to frame: --focus, or the tank's test objects (its walls would hide them)
    std::vector<int> focus;
    for (std::size_t i = 0; i < s.objects.size(); ++i) {
      const std::string& n = s.objects[i].name;
      const bool pick = !pa->focus.empty() ? n.find(pa->focus) != std::string::npos
                                           : pa->name == "tank" && !n.ends_with("/floor") && !n.ends_with("/walls");
      if (pick) focus.push_back(static_cast<int>(i));
    }
    if (!pa->focus.empty() && focus.empty())
      throw sim::InputError(sim::FileLocation{}, "--focus", "a text contained in an object name",
                            "'" + pa->focus + "'");
    // the harbour is seen from the water (north-east), the rest from the south-west
    const double azimuth_deg = pa->name == "harbour" ? 45.0 : 225.0;
    const render::PreviewCamera cam = render::FramingCamera(s, pa->width, pa->height, 60.0, focus, azimuth_deg);
    auto rs = render::RayScene::Build(std::move(s));
    const render::PreviewImage img = render::RenderPreview(*rs, cam);
    render::WritePreviewRgb(pa->out, img);
    if (!pa->exr.empty()) render::WritePreviewExr(pa->exr, img);
    std::printf("%s: %zu triangles -> %s%s%s\n", pa->name.c_str(), rs->triangle_count(), pa->out.c_str(),
                pa->exr.empty() ? "" : ", ", pa->exr.c_str());
    PrintWarnings(diagnostics);
  });
}

}  // namespace seatwin::tools
