// Robot files: both shipped files against SPEC 1.1 / 1.5 D numbers, and a table of broken files
// that must each fail with a ConfigError naming the key and what was expected.
#include "ctr/config/robot_file.h"
#include "ctr/core/units.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace ctr::config {
namespace {

using kinematics::RobotModel;
using kinematics::SectionKind;

std::string robotPath(const std::string& file) {
  return std::string(CTR_SOURCE_DIR) + "/config/robots/" + file;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

using core::kPi;
constexpr double kTol = 1e-12;

TEST(ConfigRobotFile, PaperTable2MatchesSpec) {
  const auto model = loadRobotFile(robotPath("paper-table2.yaml"));
  ASSERT_EQ(model->name(), "paper-table2");
  ASSERT_EQ(model->numTubes(), 4);
  ASSERT_EQ(model->numSections(), 3);
  EXPECT_EQ(model->numJoints(), 7);  // SPEC 1.1: 7 DoF

  // Sections innermost first: ZC (1 tube), FC (1 tube), VC (2 tubes); phi_max = curved length.
  const SectionKind kinds[] = {SectionKind::kZeroCurvature, SectionKind::kFixedCurvature,
                               SectionKind::kVariableCurvature};
  const int first[] = {0, 1, 2};
  const int count[] = {1, 1, 2};
  const double phi_max[] = {12.65e-3, 66.70e-3, 66.47e-3};
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(model->section(k).kind, kinds[k]) << k;
    EXPECT_EQ(model->section(k).first_tube, first[k]) << k;
    EXPECT_EQ(model->section(k).num_tubes, count[k]) << k;
    EXPECT_NEAR(model->section(k).phi_max, phi_max[k], kTol) << k;
  }

  // Tubes: curvature [1/m], curved length [m], stiffness relative to the FC tube, nu 0.33.
  const double kappa[] = {0, 52.63, 52.2, 52.2};
  const double curved[] = {0, 66.70e-3, 66.47e-3, 66.47e-3};
  const double rel_k[] = {0.05, 1, 5, 5};
  const double od_mm[] = {0.8, 1.4, 2.0, 2.5};
  const double k_fc = model->tube(1).bending_stiffness;
  for (int i = 0; i < 4; ++i) {
    const auto& t = model->tube(i);
    EXPECT_NEAR(t.kappa, kappa[i], 1e-9) << i;
    EXPECT_NEAR(t.curved_length, curved[i], kTol) << i;
    EXPECT_NEAR(t.bending_stiffness / k_fc, rel_k[i], kTol) << i;
    EXPECT_NEAR(t.torsional_stiffness, t.bending_stiffness / 1.33, 1e-12 * t.bending_stiffness);
    EXPECT_NEAR(2 * t.outer_radius, od_mm[i] * 1e-3, kTol) << i;
    EXPECT_LT(t.inner_radius, t.outer_radius) << i;
    if (i > 0) {
      EXPECT_LE(model->tube(i - 1).outer_radius, t.inner_radius) << i;
    }
    EXPECT_EQ(model->sectionOfTube(i), i == 3 ? 2 : i);
  }
  // Transmission geometry (documented in the file): clamps stay behind the proximal end of the
  // tube around them at every joint value, with 10 mm clearance.
  const double length_mm[] = {275.82, 253.17, 176.47, 166.47};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(model->tube(i).length, length_mm[i] * 1e-3, kTol) << i;
  for (int i = 0; i < 3; ++i) {
    const int k = model->sectionOfTube(i);
    const double stroke = model->sectionOfTube(i + 1) == k ? 0 : model->section(k).phi_max;
    EXPECT_NEAR(model->tube(i).length - model->tube(i + 1).length, stroke + 10e-3, 1e-9) << i;
  }
  // Fully retracted and fully extended placements are valid.
  Eigen::VectorXd phi = Eigen::VectorXd::Zero(3);
  EXPECT_EQ(model->checkTubeEnds(model->tubeEndsFromPhi(phi)), "");
  for (int k = 0; k < 3; ++k) phi[k] = model->section(k).phi_max;
  EXPECT_EQ(model->checkTubeEnds(model->tubeEndsFromPhi(phi)), "");
  EXPECT_EQ(model->checkPhi(phi), "");
}

TEST(ConfigRobotFile, ReferenceThreeTubeMatchesSpec15D) {
  const auto model = loadRobotFile(robotPath("reference-three-tube.yaml"));
  ASSERT_EQ(model->name(), "reference-three-tube");
  ASSERT_EQ(model->numTubes(), 3);
  ASSERT_EQ(model->numSections(), 3);  // plain tubes: one FC section each
  const double length[] = {0.25, 0.175, 0.10};
  const double straight[] = {0.15, 0.10, 0.05};
  const double od_mm[] = {1.111, 1.4789, 1.8398};
  const double id_mm[] = {0.86, 1.21, 1.5789};
  const double phi_max[] = {0.10, 0.075, 0.10};
  for (int i = 0; i < 3; ++i) {
    const auto& t = model->tube(i);
    EXPECT_NEAR(t.length, length[i], kTol) << i;
    EXPECT_NEAR(t.length - t.curved_length, straight[i], kTol) << i;
    EXPECT_NEAR(t.kappa, 10.0, 1e-9) << i;
    EXPECT_NEAR(2 * t.outer_radius, od_mm[i] * 1e-3, kTol) << i;
    EXPECT_NEAR(2 * t.inner_radius, id_mm[i] * 1e-3, kTol) << i;
    // E I with E = 50 GPa computed here independently; GJ = E I / (1 + nu), nu = 0.33.
    const double ro = od_mm[i] * 0.5e-3, ri = id_mm[i] * 0.5e-3;
    const double ei = 50e9 * kPi / 4 * (ro * ro * ro * ro - ri * ri * ri * ri);
    EXPECT_NEAR(t.bending_stiffness, ei, 1e-12 * ei) << i;
    EXPECT_NEAR(t.torsional_stiffness, ei / 1.33, 1e-12 * ei) << i;
    EXPECT_EQ(model->section(i).kind, SectionKind::kFixedCurvature) << i;
    EXPECT_EQ(model->section(i).first_tube, i);
    EXPECT_EQ(model->section(i).num_tubes, 1);
    EXPECT_NEAR(model->section(i).phi_max, phi_max[i], kTol) << i;
  }
  // The SPEC 1.5 D rows are valid placements within the joint limits.
  for (const Eigen::Vector3d& beta :
       {Eigen::Vector3d(-0.15, -0.10, -0.05), Eigen::Vector3d(-0.12, -0.06, -0.03)}) {
    const Eigen::VectorXd s_end = model->tubeEndsFromBeta(beta);
    EXPECT_EQ(model->checkTubeEnds(s_end), "");
    EXPECT_EQ(model->checkPhi(model->phiFromTubeEnds(s_end)), "");
  }
}

TEST(ConfigRobotFile, EmbeddedDefaultIsTheShippedFile) {
  EXPECT_EQ(std::string(defaultRobotText()), readFile(robotPath("paper-table2.yaml")))
      << "rebuild: the embedded default robot is stale";
  const auto model = loadDefaultRobot();
  EXPECT_EQ(model->name(), "paper-table2");
  EXPECT_EQ(model->hash(), loadRobotFile(robotPath("paper-table2.yaml"))->hash());
}

TEST(ConfigRobotFile, DefaultFollowsTheAuthorsAndTheTransmissionFileKeepsThePhysicalModel) {
  // paper-table2.yaml: the authors' convention (no transmission). paper-table2-transmission.yaml:
  // the same tubes and sections with physical transmissions, as every file without the key.
  const auto none = loadRobotFile(robotPath("paper-table2.yaml"));
  const auto physical = loadRobotFile(robotPath("paper-table2-transmission.yaml"));
  EXPECT_EQ(none->transmission(), kinematics::Transmission::kNone);
  EXPECT_EQ(physical->transmission(), kinematics::Transmission::kPhysical);
  EXPECT_EQ(physical->name(), "paper-table2-transmission");
  ASSERT_EQ(none->numTubes(), physical->numTubes());
  for (int i = 0; i < none->numTubes(); ++i) {
    EXPECT_EQ(none->tube(i).length, physical->tube(i).length) << i;
    EXPECT_EQ(none->tube(i).kappa, physical->tube(i).kappa) << i;
    EXPECT_EQ(none->tube(i).outer_radius, physical->tube(i).outer_radius) << i;
    EXPECT_EQ(none->tube(i).bending_stiffness, physical->tube(i).bending_stiffness) << i;
  }
  EXPECT_NE(none->hash(), physical->hash());
  // A file without the key means what it meant before the key existed.
  std::string text = readFile(robotPath("paper-table2-transmission.yaml"));
  const std::string key = "transmission: physical\n";
  ASSERT_NE(text.find(key), std::string::npos);
  text.erase(text.find(key), key.size());
  const auto keyless = loadRobotText(text, "keyless");
  EXPECT_EQ(keyless->transmission(), kinematics::Transmission::kPhysical);
  EXPECT_EQ(keyless->hash(), physical->hash());
  // Both are embedded under their stems; the default is the first.
  EXPECT_EQ(embeddedRobotNames(),
            (std::vector<std::string>{"paper-table2", "paper-table2-transmission"}));
  EXPECT_EQ(std::string(embeddedRobotText("paper-table2-transmission")),
            readFile(robotPath("paper-table2-transmission.yaml")))
      << "rebuild: the embedded robot is stale";
  EXPECT_EQ(loadEmbeddedRobot("paper-table2-transmission")->hash(), physical->hash());
  EXPECT_TRUE(embeddedRobotText("paper-table3").empty());
  try {
    loadEmbeddedRobot("paper-table3");
    ADD_FAILURE() << "an unknown embedded robot loaded";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("paper-table2, paper-table2-transmission"),
              std::string::npos)
        << e.what();
  }
}

TEST(ConfigRobotFile, MissingFileNamesIt) {
  try {
    loadRobotFile("/nonexistent/robot.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/robot.yaml");
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos);
  }
}

TEST(ConfigRobotFile, SiUnitAlternativesAgree) {
  // Radius keys instead of diameter keys give the same model.
  const std::string a = R"(
poisson_ratio: 0.3
tubes:
  - {length_mm: 100, curved_length_mm: 50, curvature_per_mm: 0.01, youngs_modulus_gpa: 50,
     outer_diameter_mm: 1.0, inner_diameter_mm: 0.8, phi_max_mm: 50}
)";
  const std::string b = R"(
tubes:
  - {length_mm: 100, curved_length_mm: 50, curvature_per_mm: 0.01, youngs_modulus_gpa: 50,
     outer_radius_mm: 0.5, inner_radius_mm: 0.4, phi_max_mm: 50, poisson_ratio: 0.3}
)";
  const auto ma = loadRobotText(a, "a.yaml");
  const auto mb = loadRobotText(b, "b.yaml");
  EXPECT_EQ(ma->name(), "a");  // no name key: the file's stem
  EXPECT_EQ(ma->hash(), mb->hash());
  EXPECT_EQ(ma->tube(0).name, "tube1");
}

// A valid two-tube robot with sections; each broken case edits one line of it.
const char* const kValid = R"(name: two
poisson_ratio: 0.33
tubes:
  - name: inner
    length_mm: 200
    curved_length_mm: 50
    curvature_per_mm: 0.02
    relative_bending_stiffness: 1
    outer_diameter_mm: 1.0
    inner_diameter_mm: 0.8
  - name: outer
    length_mm: 150
    curved_length_mm: 40
    curvature_per_mm: 0.01
    relative_bending_stiffness: 3
    outer_diameter_mm: 1.6
    inner_diameter_mm: 1.2
sections:
  - kind: FC
    tubes: [inner]
    phi_max_mm: 50
  - kind: FC
    tubes: [outer]
    phi_max_mm: 40
)";

std::string replaceOnce(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) {
    ADD_FAILURE() << "test text lacks '" << from << "'";
    return text;
  }
  text.replace(at, from.size(), to);
  return text;
}

struct BrokenCase {
  const char* what;
  std::string text;
  std::string fragment;  // expected in what()
};

TEST(ConfigRobotFile, ValidBaseTextLoads) {
  const auto m = loadRobotText(kValid, "two.yaml");
  EXPECT_EQ(m->numTubes(), 2);
  EXPECT_EQ(m->numSections(), 2);
}

TEST(ConfigRobotFile, BrokenFilesFailWithFileKeyAndExpectation) {
  const std::string v = kValid;
  const BrokenCase cases[] = {
      {"not YAML", "tubes: [ {", "expected valid YAML"},
      {"empty", "", "expected a map with keys name, tubes, sections, got an empty document"},
      {"top level list", "- 1\n- 2\n", "expected a map"},
      {"missing tubes", "name: x\n", "tubes: missing; expected a list of tubes"},
      {"tubes not a list", "tubes: 3\n", "tubes: expected a non-empty list of tubes, got '3'"},
      {"empty tube list", "tubes: []\n", "tubes: expected a non-empty list"},
      {"unknown top key", v + "colour: red\n", "colour: unknown key; expected one of"},
      {"typo in tube key", replaceOnce(v, "length_mm: 200", "lenght_mm: 200"),
       "tubes[0].lenght_mm: unknown key"},
      {"missing length", replaceOnce(v, "    length_mm: 200\n", ""),
       "tubes[0].length_mm: missing; expected the total length"},
      {"length wrong type", replaceOnce(v, "length_mm: 200", "length_mm: [200]"),
       "tubes[0].length_mm: expected a number, got a list"},
      {"length not a number", replaceOnce(v, "length_mm: 200", "length_mm: long"),
       "tubes[0].length_mm: expected a number, got 'long'"},
      {"negative length", replaceOnce(v, "length_mm: 150", "length_mm: -150"),
       "tubes[1].length_mm: expected a positive number, got '-150'"},
      {"infinite length", replaceOnce(v, "length_mm: 150", "length_mm: .inf"),
       "tubes[1].length_mm: expected a finite number, got '.inf'"},
      {"nan curvature", replaceOnce(v, "curvature_per_mm: 0.01", "curvature_per_mm: .nan"),
       "tubes[1].curvature_per_mm: expected a finite number"},
      {"overflowing number", replaceOnce(v, "length_mm: 150", "length_mm: 1e999"),
       "tubes[1].length_mm: expected a finite number"},
      {"negative curvature", replaceOnce(v, "curvature_per_mm: 0.01", "curvature_per_mm: -0.01"),
       "tubes[1].curvature_per_mm: expected a number >= 0"},
      {"curved longer than total", replaceOnce(v, "curved_length_mm: 40", "curved_length_mm: 151"),
       "tubes[1].curved_length_mm: expected at most length_mm (150 mm), got 151 mm"},
      {"curvature without curved part",
       replaceOnce(v, "curved_length_mm: 40", "curved_length_mm: 0"),
       "tubes[1].curvature_per_mm: expected 0 for a tube with curved_length_mm 0"},
      {"inner wider than outer", replaceOnce(v, "outer_diameter_mm: 1.0", "outer_diameter_mm: 1.3"),
       "tubes[0].outer_diameter_mm: expected at most the inner diameter of the next outer tube "
       "'outer' (1.2 mm), got 1.3 mm"},
      {"inner diameter above outer",
       replaceOnce(v, "inner_diameter_mm: 1.2", "inner_diameter_mm: 1.7"),
       "tubes[1].inner_diameter_mm: expected less than the outer size"},
      {"both outer keys",
       replaceOnce(v, "outer_diameter_mm: 1.6", "outer_diameter_mm: 1.6\n    outer_radius_mm: 0.8"),
       "tubes[1].outer_radius_mm: expected only one of outer_diameter_mm and outer_radius_mm"},
      {"no outer size", replaceOnce(v, "    outer_diameter_mm: 1.6\n", ""),
       "tubes[1].outer_diameter_mm: missing; expected outer_diameter_mm or outer_radius_mm"},
      {"no inner size", replaceOnce(v, "    inner_diameter_mm: 1.2\n", ""),
       "tubes[1].inner_diameter_mm: missing; expected inner_diameter_mm or inner_radius_mm"},
      {"no stiffness", replaceOnce(v, "    relative_bending_stiffness: 3\n", ""),
       "tubes[1].youngs_modulus_gpa: missing; expected youngs_modulus_gpa or "
       "relative_bending_stiffness"},
      {"mixed stiffness forms",
       replaceOnce(v, "relative_bending_stiffness: 3", "youngs_modulus_gpa: 50"),
       "tubes[1].youngs_modulus_gpa: expected relative_bending_stiffness as in tubes[0]"},
      {"zero stiffness",
       replaceOnce(v, "relative_bending_stiffness: 3", "relative_bending_stiffness: 0"),
       "tubes[1].relative_bending_stiffness: expected a positive number"},
      {"no poisson ratio", replaceOnce(v, "poisson_ratio: 0.33\n", ""),
       "tubes[0].poisson_ratio: missing; expected poisson_ratio here or at the top level"},
      {"poisson ratio out of range", replaceOnce(v, "poisson_ratio: 0.33", "poisson_ratio: 0.7"),
       "poisson_ratio: expected a number in (-1, 0.5), got '0.7'"},
      {"duplicate tube name", replaceOnce(v, "name: outer", "name: inner"),
       "tubes[1].name: expected a unique tube name, got 'inner' twice"},
      {"tube name not a string", replaceOnce(v, "name: outer", "name: [a]"),
       "tubes[1].name: expected a string, got a list"},
      {"tube not a map", replaceOnce(v, "  - name: outer\n", "  - 7\n  - name: outer\n"),
       "tubes[1]: expected a map, got '7'"},
      {"unknown section kind",
       replaceOnce(v, "kind: FC\n    tubes: [outer]", "kind: XC\n    tubes: [outer]"),
       "sections[1].kind: expected one of ZC, FC, VC, got 'XC'"},
      {"VC with one tube",
       replaceOnce(v, "kind: FC\n    tubes: [outer]", "kind: VC\n    tubes: [outer]"),
       "sections[1].tubes: expected exactly two tubes for a VC section, got 1"},
      {"VC with three tubes",
       replaceOnce(replaceOnce(v, "  - kind: FC\n    tubes: [outer]\n    phi_max_mm: 40\n", ""),
                   "kind: FC\n    tubes: [inner]", "kind: VC\n    tubes: [inner, outer, outer]"),
       "sections[0].tubes: expected exactly two tubes for a VC section, got 3"},
      {"ZC with a curved tube",
       replaceOnce(v, "kind: FC\n    tubes: [outer]", "kind: ZC\n    tubes: [outer]"),
       "sections[1].kind: expected FC for the curved tube 'outer'"},
      {"unknown tube in section", replaceOnce(v, "tubes: [outer]", "tubes: [middle]"),
       "sections[1].tubes[0]: expected 'outer' (sections list the tubes in order"},
      {"tube left out",
       replaceOnce(v, "  - kind: FC\n    tubes: [outer]\n    phi_max_mm: 40\n", ""),
       "sections: expected every tube in a section; 'outer' is in none"},
      {"missing phi_max", replaceOnce(v, "    phi_max_mm: 40\n", ""),
       "sections[1].phi_max_mm: missing; expected the extension limit in mm"},
      {"phi_max beyond tube", replaceOnce(v, "phi_max_mm: 40", "phi_max_mm: 151"),
       "sections[1].phi_max_mm: expected at most the length of tube 'outer' (150 mm)"},
      {"tubes of section not a list", replaceOnce(v, "tubes: [outer]", "tubes: outer"),
       "sections[1].tubes: expected a list of tube names, got 'outer'"},
      {"sections not a list", v.substr(0, v.find("sections:")) + "sections: {}\n",
       "sections: expected a non-empty list of sections, got a map"},
      {"phi_max on a tube with sections",
       replaceOnce(v, "    inner_diameter_mm: 1.2\n",
                   "    inner_diameter_mm: 1.2\n    phi_max_mm: 3\n"),
       "tubes[1].phi_max_mm: expected no phi_max_mm on a tube when sections are given"},
      {"plain tube without phi_max", v.substr(0, v.find("sections:")),
       "tubes[0].phi_max_mm: missing; expected the tube's extension limit"},
      {"unknown transmission", "transmission: gears\n" + v,
       "transmission: expected none (base angles act at the base plane) or physical"},
      {"transmission not a string", "transmission: [none]\n" + v, "transmission: expected"},
      {"duplicate key", replaceOnce(v, "length_mm: 150", "length_mm: 150\n    length_mm: 160"),
       "tubes[1].length_mm: expected each key once"},
  };
  for (const BrokenCase& c : cases) {
    SCOPED_TRACE(c.what);
    try {
      loadRobotText(c.text, "broken.yaml");
      ADD_FAILURE() << "loaded without error";
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind("broken.yaml", 0), 0u) << msg;  // names the file first
      EXPECT_NE(msg.find(c.fragment), std::string::npos) << "message: " << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
      EXPECT_EQ(e.file(), "broken.yaml");
    }
  }
}

TEST(ConfigRobotFile, ErrorsGiveTheLine) {
  try {
    loadRobotText(replaceOnce(kValid, "length_mm: 150", "length_mm: -150"), "f.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line(), 12);
    EXPECT_EQ(e.key(), "tubes[1].length_mm");
    EXPECT_EQ(std::string(e.what()).rfind("f.yaml:12: tubes[1].length_mm: ", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace ctr::config
