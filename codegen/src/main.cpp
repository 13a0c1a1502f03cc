// robot-codegen: URDF + robot config -> fixed-size, allocation-free C++ dynamics.
//
//   robot-codegen --config robot/iiwa14/robot.yaml --out build/generated/iiwa14 [--lane-width 8]
//
// Stages: parse the config and the URDF (urdfdom) into a KinematicTree, run every emitter in
// memory, then write the files atomically. Exits 1 with "robot-codegen: error: FILE: ..." on
// any bad input and writes nothing.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>

#include "emitters.hpp"
#include "error.hpp"
#include "robot_config.hpp"

namespace codegen {

namespace {

// A robot with mimic joints that move (emit_mimic.cpp): the same files, each holding the full tree's code
// in <ns>::full followed by the routines of the coordinates in <ns>.
std::vector<GeneratedFile> emit_all_with_mimics(const EmitContext& ctx) {
  const EmitContext full{ctx.tree, ctx.ns + "::full", ctx.provenance, ctx.lane_width};
  const std::pair<std::string, std::string (*)(const EmitContext&)> algorithms[] = {
      {"kinematics.cpp", emit_kinematics}, {"rnea.cpp", emit_rnea},
      {"crba.cpp", emit_crba}, {"minv.cpp", emit_minv},
      {"aba.cpp", emit_aba}, {"rnea_derivatives.cpp", emit_rnea_derivatives},
      {"aba_derivatives.cpp", emit_aba_derivatives}, {"node_derivatives.cpp", emit_node}};
  std::vector<GeneratedFile> files = {
      {"include/" + ctx.ns + "/dynamics.hpp", emit_header(ctx)},
      {"src/model_detail.hpp", emit_detail(full) + emit_mimic_detail(ctx)},
      {"src/lane_passes.hpp", emit_lane_passes(full)}};
  for (const auto& [name, emit] : algorithms) files.push_back({"src/" + name, emit(full) + emit_mimic_routines(ctx, name)});
  return files;
}

}  // namespace

std::vector<GeneratedFile> emit_all(const EmitContext& ctx) {
  if (ctx.tree.has_mimic()) return emit_all_with_mimics(ctx);
  return {
      {"include/" + ctx.ns + "/dynamics.hpp", emit_header(ctx)},
      {"src/model_detail.hpp", emit_detail(ctx)},
      {"src/lane_passes.hpp", emit_lane_passes(ctx)},
      {"src/kinematics.cpp", emit_kinematics(ctx)},
      {"src/rnea.cpp", emit_rnea(ctx)},
      {"src/crba.cpp", emit_crba(ctx)},
      {"src/minv.cpp", emit_minv(ctx)},
      {"src/aba.cpp", emit_aba(ctx)},
      {"src/rnea_derivatives.cpp", emit_rnea_derivatives(ctx)},
      {"src/aba_derivatives.cpp", emit_aba_derivatives(ctx)},
      {"src/node_derivatives.cpp", emit_node(ctx)},
  };
}

}  // namespace codegen

int main(int argc, char** argv) {
  CLI::App app{"robot-codegen: generate fixed-size C++ dynamics for a fixed-base robot from its URDF"};
  std::string config_path, out_dir, label;
  int lane_width = 4;
  app.add_option("--config", config_path, "robot config (YAML: name, urdf, ee_frame, gravity, armature, base_link, tip_link, locked_joints; codegen/README.md)")->required();
  app.add_option("--out", out_dir, "output folder (include/<name>/dynamics.hpp and src/*.cpp are written there)")->required();
  app.add_option("--label", label, "how the sources are named in the file banners (default: the paths as given)");
  app.add_option("--lane-width", lane_width,
                 "doubles per SIMD pack in the lane passes: 8 for an ISA with AVX-512, else 4 (rbd/lanes.hpp's kWidth; "
                 "the generated code checks it)")
      ->check(CLI::IsMember({4, 8}));
  CLI11_PARSE(app, argc, argv);

  try {
    const codegen::RobotConfig config = codegen::load_config(config_path);
    const std::string urdf = codegen::resolved_urdf_path(config);
    const codegen::KinematicTree tree = codegen::build_tree(urdf, config);
    const codegen::EmitContext ctx{tree, config.name,
                                   label.empty() ? "from " + urdf + " and " + config_path : "from " + label, lane_width};
    const std::vector<codegen::GeneratedFile> files = codegen::emit_all(ctx);
    for (const auto& f : files) {
      codegen::write_file_atomically((std::filesystem::path(out_dir) / f.path).string(), f.content);
    }
  } catch (const codegen::Error& e) {
    std::cerr << "robot-codegen: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "robot-codegen: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
