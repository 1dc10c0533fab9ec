#pragma once
// Robot description files (YAML, config/robots/*.yaml) to immutable kinematics models.
// Files speak millimetres and name their units in their keys (`length_mm`, `curvature_per_mm`,
// `youngs_modulus_gpa`); the model is SI. The schema is documented in config/robots/README.md.
// yaml-cpp stays inside src/config (STYLE: heavy third-party headers only in .cpp files).
//
// CONTRACT (owner: foundation helper) used by the app, roadmap, IK and haptics modules.

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "ctr/core/bad_input.h"
#include "ctr/kinematics/robot_model.h"

namespace ctr::config {

/// A robot file that cannot be used: unreadable, not YAML, a key missing or of the wrong type,
/// a value out of range, or a model RobotModel rejects. what() reads
/// "<file>[:line]: <key>: expected <what>, got <what>" on one line.
class ConfigError : public std::runtime_error, public core::BadInput {
 public:
  /// file: the file (or name given for a text); key: dotted path such as `tubes[1].length_mm`
  /// (empty for whole-file problems); line: 1-based, 0 if unknown; message: the rest.
  ConfigError(std::string file, std::string key, int line, const std::string& message);

  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  int line() const { return line_; }

 private:
  std::string file_;
  std::string key_;
  int line_ = 0;
};

/// Loads a robot file. Throws ConfigError (never anything else for bad content) naming the file,
/// the key and what was expected. The model is validated (RobotModel's own checks included).
std::shared_ptr<const kinematics::RobotModel> loadRobotFile(const std::string& path);

/// Parses robot YAML text; name_for_errors stands for the file in error messages (and names the
/// model when the text has no `name` key).
std::shared_ptr<const kinematics::RobotModel> loadRobotText(const std::string& text,
                                                            const std::string& name_for_errors);

/// The text of config/robots/paper-table2.yaml as it was when this library was built.
std::string_view defaultRobotText();

/// The default robot (SPEC 1.1, the paper's Table II) from the embedded text: works without
/// the source tree. Name for errors: "<embedded>/paper-table2.yaml".
std::shared_ptr<const kinematics::RobotModel> loadDefaultRobot();

/// The robot files embedded at build time, by the stem of their config/robots file: the default
/// "paper-table2" first, then "paper-table2-transmission" (the same robot with physical
/// transmissions, SPEC 1.1).
std::vector<std::string> embeddedRobotNames();
/// An embedded robot file's text; empty if no embedded robot has that name.
std::string_view embeddedRobotText(std::string_view name);
/// Loads an embedded robot by name; throws ConfigError listing the known names otherwise.
std::shared_ptr<const kinematics::RobotModel> loadEmbeddedRobot(std::string_view name);

}  // namespace ctr::config
