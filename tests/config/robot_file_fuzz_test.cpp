// Seeded fuzz of the robot file parser: mutated shipped files must either load or throw
// ConfigError, never crash or throw anything else. Seed: CTR_TEST_SEED (printed).
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/test_seed.h"
#include "ctr/config/robot_file.h"

namespace ctr::config {
namespace {

std::uint32_t testSeed() { return static_cast<std::uint32_t>(test_support::envSeed(20261213u)); }

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

/// One random edit: byte flips, deletions, duplications, YAML-significant characters, numbers
/// swapped for odd values, lines dropped or repeated.
std::string mutate(std::string text, std::mt19937& rng) {
  static const std::vector<std::string> kTokens = {":",
                                                   "-",
                                                   "[",
                                                   "]",
                                                   "{",
                                                   "}",
                                                   ",",
                                                   "#",
                                                   "&a",
                                                   "*a",
                                                   "!!str",
                                                   "\n",
                                                   "  ",
                                                   "'",
                                                   "\"",
                                                   "|",
                                                   ">",
                                                   "?",
                                                   "~",
                                                   "null",
                                                   ".inf",
                                                   "-.nan",
                                                   "1e999",
                                                   "-0",
                                                   "0",
                                                   "1e-300",
                                                   "nan",
                                                   "0x10",
                                                   "VC",
                                                   "ZC",
                                                   "FC",
                                                   "tubes",
                                                   "sections",
                                                   "phi_max_mm",
                                                   "length_mm",
                                                   "\t",
                                                   "%YAML 1.2",
                                                   "---",
                                                   "...",
                                                   "\xff\xfe",
                                                   std::string(1, '\0')};
  auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  const int edits = 1 + static_cast<int>(pick(4));
  for (int e = 0; e < edits && !text.empty(); ++e) {
    const std::size_t at = pick(text.size());
    switch (pick(7)) {
      case 0:
        text[at] = static_cast<char>(pick(256));
        break;
      case 1:
        text.erase(at, 1 + pick(20));
        break;
      case 2:
        text.insert(at, kTokens[pick(kTokens.size())]);
        break;
      case 3:
        text.insert(at, text.substr(at, 1 + pick(80)));
        break;
      case 4: {  // replace the number starting at or after `at`
        const std::size_t d = text.find_first_of("0123456789", at);
        if (d == std::string::npos) break;
        const std::size_t end = text.find_first_not_of("0123456789.", d);
        const char* odd[] = {"-1", "0", "1e308", "1e-320", "999999", ".nan", "x", "[]", "{}"};
        text.replace(d, end == std::string::npos ? std::string::npos : end - d, odd[pick(9)]);
        break;
      }
      case 5: {  // drop a line
        const std::size_t b = text.rfind('\n', at);
        const std::size_t end = text.find('\n', at);
        const std::size_t from = b == std::string::npos ? 0 : b;
        text.erase(from, end == std::string::npos ? std::string::npos : end - from);
        break;
      }
      default: {  // repeat a line
        const std::size_t b = text.rfind('\n', at);
        const std::size_t end = text.find('\n', at);
        const std::size_t from = b == std::string::npos ? 0 : b;
        text.insert(from,
                    text.substr(from, end == std::string::npos ? std::string::npos : end - from));
        break;
      }
    }
  }
  return text;
}

TEST(ConfigRobotFileFuzz, MutatedFilesLoadOrThrowConfigError) {
  const std::uint32_t seed = testSeed();
  std::printf("robot file fuzz seed %u (override with CTR_TEST_SEED)\n", seed);
  std::mt19937 rng(seed);
  const std::string dir = std::string(CTR_SOURCE_DIR) + "/config/robots/";
  const std::vector<std::string> corpus = {readFile(dir + "paper-table2.yaml"),
                                           readFile(dir + "reference-three-tube.yaml")};
  ASSERT_FALSE(corpus[0].empty());
  ASSERT_FALSE(corpus[1].empty());
  int loaded = 0, rejected = 0;
  constexpr int kCases = 3000;
  for (int n = 0; n < kCases; ++n) {
    const std::string text = mutate(corpus[n % corpus.size()], rng);
    try {
      const auto model = loadRobotText(text, "fuzz.yaml");
      ASSERT_NE(model, nullptr);
      ASSERT_GE(model->numTubes(), 1);
      ++loaded;
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      ASSERT_EQ(msg.rfind("fuzz.yaml", 0), 0u) << "case " << n << ": " << msg;
      ++rejected;
    } catch (const std::exception& e) {
      FAIL() << "case " << n << " threw a non-ConfigError: " << e.what() << "\n--- text ---\n"
             << text;
    }
  }
  std::printf("%d loaded, %d rejected\n", loaded, rejected);
  EXPECT_GT(rejected, kCases / 10);  // the mutations do break files
  EXPECT_GT(loaded, 0);              // and some are harmless (comments, whitespace)
}

}  // namespace
}  // namespace ctr::config
