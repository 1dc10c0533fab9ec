// `ctrguide anatomy info FILE` (counts, bounding box, volume, watertightness, components) and
// `ctrguide anatomy generate --preset P --out FILE.stl` (the procedural ventricles).
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cmd_fk.h"
#include "command_registry.h"
#include "ctr/anatomy/anatomy.h"
#include "ctr/anatomy/generator.h"

namespace ctr::app {
namespace {

struct InfoOptions {
  std::string file;
  std::string units = "mm";
  bool json = false;
};

struct GenerateOptions {
  std::string preset = "hydrocephalus";
  std::string out;
  double voxel_mm = 1.0;
  double enlargement = 1.0;
  std::string septum = "intact";
  bool right_only = false;
};

anatomy::LengthUnit unitsArg(const std::string& text) {
  try {
    return anatomy::parseLengthUnit(text);
  } catch (const std::invalid_argument& e) {
    throw UsageError{std::string("--units: ") + e.what()};
  }
}

void printReport(const std::string& name, const anatomy::MeshReport& r, bool json) {
  const Eigen::Vector3d lo = r.bbox_min * 1e3, hi = r.bbox_max * 1e3, ext = hi - lo;
  if (json) {
    std::printf("{\n  \"file\": %s,\n", jsonString(name).c_str());
    std::printf("  \"input_vertices\": %d,\n  \"vertices\": %d,\n  \"triangles\": %d,\n",
                r.input_vertices, r.vertices, r.triangles);
    std::printf("  \"bbox_min_mm\": %s,\n  \"bbox_max_mm\": %s,\n", jsonArray(lo).c_str(),
                jsonArray(hi).c_str());
    std::printf("  \"volume_ml\": %s,\n  \"area_mm2\": %s,\n  \"max_edge_mm\": %s,\n",
                jsonNumber(r.volume * 1e6).c_str(), jsonNumber(r.area * 1e6).c_str(),
                jsonNumber(r.max_edge * 1e3).c_str());
    std::printf("  \"watertight\": %s,\n  \"open_edges\": %d,\n  \"non_manifold_edges\": %d,\n",
                r.watertight() ? "true" : "false", r.open_edges, r.non_manifold_edges);
    std::printf(
        "  \"inconsistent_edges\": %d,\n  \"degenerate_triangles\": %d,\n  \"components\": %d\n}\n",
        r.inconsistent_edges, r.degenerate_triangles, r.components);
    return;
  }
  std::printf("file          %s\n", name.c_str());
  std::printf("vertices      %d welded (%d in the file)\n", r.vertices, r.input_vertices);
  std::printf("triangles     %d (%d degenerate)\n", r.triangles, r.degenerate_triangles);
  std::printf("bounding box  [%.2f, %.2f, %.2f] .. [%.2f, %.2f, %.2f] mm (%.1f x %.1f x %.1f mm)\n",
              lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z(), ext.x(), ext.y(), ext.z());
  std::printf("volume        %.3f mL%s\n", r.volume * 1e6,
              r.volume < 0 ? " (negative: normals point inwards)" : "");
  std::printf("area          %.1f mm^2, longest edge %.3f mm\n", r.area * 1e6, r.max_edge * 1e3);
  std::printf(
      "watertight    %s (%d open edges, %d non-manifold edges, %d inconsistently oriented)\n",
      r.watertight() ? "yes" : "no", r.open_edges, r.non_manifold_edges, r.inconsistent_edges);
  std::printf("components    %d\n", r.components);
}

void runInfo(const InfoOptions& o) {
  anatomy::MeshReport r;
  try {
    anatomy::loadMesh(o.file, unitsArg(o.units), &r);
  } catch (const std::runtime_error& e) {
    throw UsageError{e.what()};
  }
  printReport(o.file, r, o.json);
}

void runGenerate(const GenerateOptions& o) {
  anatomy::GeneratorOptions g;
  try {
    g.preset = anatomy::parseVentriclePreset(o.preset);
  } catch (const std::invalid_argument& e) {
    throw UsageError{std::string("--preset: ") + e.what()};
  }
  if (!(o.voxel_mm >= 0.25 && o.voxel_mm <= 5)) throw UsageError{"--voxel-mm: expected 0.25..5"};
  g.voxel_size = o.voxel_mm * 1e-3;
  if (!(o.enlargement >= 0.5 && o.enlargement <= 3)) {
    throw UsageError{"--enlargement: expected 0.5..3"};
  }
  if (o.enlargement != 1.0 && g.preset == anatomy::VentriclePreset::kNormal) {
    throw UsageError{"--enlargement: applies to the hydrocephalus presets only"};
  }
  g.enlargement = o.enlargement;
  g.both_sides = !o.right_only;
  try {
    g.septum = anatomy::parseSeptum(o.septum);
  } catch (const std::invalid_argument& e) {
    throw UsageError{std::string("--septum: ") + e.what()};
  }
  if (g.septum == anatomy::Septum::kFenestrated && o.right_only) {
    throw UsageError{"--septum fenestrated: needs both sides (not with --right-only)"};
  }
  const anatomy::GeneratedVentricles v = anatomy::generateVentricles(g);
  anatomy::writeStl(v.mesh, o.out, anatomy::LengthUnit::kMillimetre);
  printReport(o.out, anatomy::analyseMesh(v.mesh), false);
  const Eigen::Vector3d p = v.landmarks.entry_W * 1e3, d = v.landmarks.entry_dir_W;
  std::printf("# scene snippet (binary STL written in millimetres):\n");
  std::printf(
      "base:\n  position_mm: [%.3f, %.3f, %.3f]\n  direction: [%.5f, %.5f, %.5f]\ntargets_mm:\n",
      p.x(), p.y(), p.z(), d.x(), d.y(), d.z());
  for (const Eigen::Vector3d& t : v.landmarks.floor_targets_W) {
    std::printf("  - [%.3f, %.3f, %.3f]\n", t.x() * 1e3, t.y() * 1e3, t.z() * 1e3);
  }
}

const CommandRegistrar kRegisterAnatomy("anatomy", [](CLI::App& root) {
  CLI::App* sub =
      root.add_subcommand("anatomy", "Anatomy meshes: inspect a file, generate ventricles.");
  sub->require_subcommand(1);
  auto info = std::make_shared<InfoOptions>();
  CLI::App* i = sub->add_subcommand(
      "info",
      "Counts, bounding box, volume, watertightness and components of a mesh file (STL, OBJ, PLY). "
      "Exit code 2 when the file cannot be used (the reason names it).");
  i->add_option("FILE", info->file, "mesh file")->required();
  i->add_option("--units", info->units, "units of the file: mm or m")->capture_default_str();
  i->add_flag("--json", info->json, "print JSON");
  i->callback([info] { runInfo(*info); });
  auto gen = std::make_shared<GenerateOptions>();
  CLI::App* g = sub->add_subcommand(
      "generate",
      "Procedural lateral ventricles (deterministic), written as binary STL in millimetres, "
      "with the entry and target landmarks as a scene snippet.");
  g->add_option("--preset", gen->preset, "normal, hydrocephalus or severe-hydrocephalus")
      ->capture_default_str();
  g->add_option("--out", gen->out, "output STL file")->required();
  g->add_option("--voxel-mm", gen->voxel_mm, "meshing resolution [mm]")->capture_default_str();
  g->add_option("--enlargement", gen->enlargement,
                "hydrocephalus: cross-sections this many times the preset's (the default scene: "
                "2.5)")
      ->capture_default_str();
  g->add_option("--septum", gen->septum,
                "intact (two separate ventricles) or fenestrated (a window joins them; the "
                "default scene)")
      ->capture_default_str();
  g->add_flag("--right-only", gen->right_only, "only the right lateral ventricle");
  g->callback([gen] { runGenerate(*gen); });
});

}  // namespace
}  // namespace ctr::app
