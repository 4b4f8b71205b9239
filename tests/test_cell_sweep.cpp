// Parameter cells in sweeps ([roa] certify_cells; sweeps/run/cell.h, docs/sweeps.md
// "Parameter cells"), end to end through the CLI: a 3-point slew-rate sweep's cells equal
// `roasweep roa --cell slew_rate=LO:HI` of the same point bit for bit (the independent path:
// one point solved and its cell proven by the roa command), the cell interval lies inside the
// point's own certified interval (the point is in the cell, so a proof for the whole cell
// cannot prove more than the point's: docs/certificates.md), 1 and 2 threads and a killed and
// resumed run give identical files, a cell the model refuses carries its reason, and configs
// that cannot have cells are refused with exit 2.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/interval.h"
#include "models/registry.h"
#include "outputs/results_file.h"
#include "sweeps/run/cell.h"
#include "sweeps/schema/results_schema.h"
#include "results_diff.h"
#include "sweep_support.h"

namespace roasweep {
namespace {

using namespace sweeptest;
namespace fs = std::filesystem;

// The axis values out of order: cells are between adjacent values in ascending order.
const std::string kSlewCells = R"(
[model]
medium = "vacuum"
radius_mm = 0.5

[controller]
beta = 1e-6

[roa]
tol_mm = 0.05
certify_cells = true

[[sweep.axis]]
key = "slew_rate"
values = [81.62, 40, 60]
)";

const ResultDataset& column(const ResultsFile& f, const std::string& name) {
  for (const ResultDataset& d : f.results)
    if (d.name == name) return d;
  throw std::runtime_error("no dataset results/" + name);
}

class CellSweep : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    write(config(), kSlewCells);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path config() { return dir_->path / "cells.toml"; }
  // The runs of the sweep with 1 and 2 threads, made on first use (sweep_support.h).
  static fs::path ref1() { return reference_run(dir_->path, config(), "1"); }
  static fs::path ref2() { return reference_run(dir_->path, config(), "2"); }
  static inline TempDir* dir_ = nullptr;
};

TEST_F(CellSweep, EachCellIsRoaCellOfTheSamePointBitForBit) {
  const ResultsFile f = read_results(ref1().string());
  const auto& lo = column(f, "cell_lo").values;
  const auto& hi = column(f, "cell_hi").values;
  const auto& low = column(f, "cell_x_L_certified").values;
  const auto& high = column(f, "cell_x_H_certified").values;
  const auto& status = column(f, "cell_status").values;
  const auto& ctl = column(f, "cell_controller").values;
  const auto& pieces = column(f, "cell_pieces").values;
  const auto& boxes = column(f, "cell_boxes").values;
  const auto& reason = column(f, "cell_reason").texts;
  const auto& proof = column(f, "cell_proof").texts;
  const auto& point_low = column(f, "x_L_certified").values;
  const auto& point_high = column(f, "x_H_certified").values;
  ASSERT_EQ(lo.size(), 3u);
  // The legends say what the codes are.
  EXPECT_EQ(find_attr(column(f, "cell_status").attrs, "legend")->text, "0 proven, 1 refused, 2 not_applicable");
  EXPECT_EQ(find_attr(column(f, "cell_controller").attrs, "legend")->text, "0 none, 1 upper_end");
  EXPECT_EQ(column(f, "cell_lo").units, "m/s");
  EXPECT_EQ(column(f, "cell_x_L_certified").units, "m");

  // 40 mm/s (point 1), the lowest value: no cell below it, and the reason says so.
  EXPECT_EQ(status[1], 2);
  EXPECT_EQ(ctl[1], 0);
  EXPECT_TRUE(std::isnan(lo[1]) && std::isnan(hi[1]) && std::isnan(low[1]) && std::isnan(high[1]));
  EXPECT_NE(reason[1].find("lowest value of the axis slew_rate"), std::string::npos) << reason[1];

  // 81.62 (point 0) proves [60, 81.62], 60 (point 2) proves [40, 60]: each as roa --cell does.
  const struct {
    std::size_t i;
    const char* s;
    double lo_si, hi_si;
    const char* cell;
  } cells[] = {{0, "81.62", 60e-3, 81.62e-3, "slew_rate=60:81.62"}, {2, "60", 40e-3, 60e-3, "slew_rate=40:60"}};
  for (const auto& c : cells) {
    SCOPED_TRACE(c.cell);
    EXPECT_EQ(status[c.i], 0) << reason[c.i];
    EXPECT_EQ(ctl[c.i], 1);
    EXPECT_TRUE(reason[c.i].empty()) << reason[c.i];
    EXPECT_DOUBLE_EQ(lo[c.i], c.lo_si);
    EXPECT_DOUBLE_EQ(hi[c.i], c.hi_si);
    std::string out;
    const CliResult r = run_cli("roa --medium vacuum --radius 0.5 --beta 1e-6 --tol 0.05 --slew-rate " +
                                    std::string(c.s) + " --cell " + c.cell + " --json",
                                dir_->path / "roa_err", &out);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(out);
    const auto& cell = j.at("cell");
    // The JSON shows the proven bounds in mm rounded toward zero (mul_down), the file SI.
    EXPECT_EQ(cell.at("x_L_certified_mm").get<double>(), mul_down(low[c.i], 1.0 / 1e-3));
    EXPECT_EQ(cell.at("x_H_certified_mm").get<double>(), mul_down(high[c.i], 1.0 / 1e-3));
    EXPECT_EQ(cell.at("proof").get<std::string>(), proof[c.i]);
    EXPECT_EQ(cell.at("pieces").get<double>(), pieces[c.i]);
    EXPECT_EQ(cell.at("boxes").get<double>(), boxes[c.i]);
    // The point itself lies in the cell: the cell's interval is inside the point's own, and a
    // real interval (measured: 0.68 and 0.76 of the point's).
    EXPECT_GT(low[c.i], 0.0);
    EXPECT_GT(high[c.i], 0.0);
    EXPECT_LE(low[c.i], point_low[c.i]);
    EXPECT_LE(high[c.i], point_high[c.i]);
    EXPECT_GT(low[c.i], 0.5 * point_low[c.i]);
  }
  // With beta fixed the gains do not depend on S (the LQR of the feedback-linearised loop has
  // no S in it), and S enters the proof only through the saturation level alpha S_lo: a slew
  // rate cell is then the point certificate of its lower end (docs/certificates.md).
  EXPECT_EQ(low[0], point_low[2]);
  EXPECT_EQ(high[0], point_high[2]);
  EXPECT_EQ(low[2], point_low[1]);
  EXPECT_EQ(high[2], point_high[1]);
}

TEST_F(CellSweep, OneAndTwoThreadsAndAResumedRunGiveIdenticalFiles) {
  const auto d = differences(ref1().string(), ref2().string());
  EXPECT_TRUE(d.empty()) << d.front();
  // Killed after the first journaled point, then resumed: the cells of the journaled point
  // come from the journal, the others are computed again; the file is the same.
  TempDir t;
  const fs::path out = t.path / "killed.h5", journal = out.string() + ".journal";
  const pid_t pid = spawn({"run", config().string(), "--quiet", "--threads", "1", "-o", out.string()}, t.path / "e1");
  int st = 0;
  const bool killed = signal_after(pid, journal, 2, SIGKILL, &st);
  if (killed) {
    ASSERT_TRUE(fs::exists(journal));
    const CliResult r = run_cli("run " + quote(config().string()) + " --quiet --threads 2 --resume -o " +
                                    quote(out.string()),
                                t.path / "e2");
    ASSERT_EQ(r.status, 0) << r.err;
  } else {
    ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);  // finished before the kill: still compared
  }
  const auto d2 = differences(ref2().string(), out.string());
  EXPECT_TRUE(d2.empty()) << d2.front();
}

// Runs a two-point vacuum sweep along `key` (its TOML `values`) with certify_cells; the
// results file is written to *out.
void run_cell_axis(const TempDir& t, const std::string& key, const std::string& values, fs::path* out) {
  const fs::path cfg = t.path / (key + ".toml");
  write(cfg, "[model]\nmedium = \"vacuum\"\n[controller]\nbeta = 1e-6\n[roa]\ntol_mm = 0.05\n"
             "certify_cells = true\n[[sweep.axis]]\nkey = \"" + key + "\"\nvalues = " + values + "\n");
  *out = t.path / (key + ".h5");
  const CliResult r = run_cli("run " + quote(cfg.string()) + " --quiet -o " + quote(out->string()), t.path / "err");
  ASSERT_EQ(r.status, 0) << r.err;  // a refused cell is information about the cell, not a failed point
}

TEST(CellSweepMagnet, AMagnetScaleAxisCertifiesItsCells) {
  // Source: the cell [0.999, 1] of the point k = 1 (the family claim: each plant at its own
  // equilibrium) is bounded by the point certificate of its upper end, the point itself.
  TempDir t;
  fs::path out;
  ASSERT_NO_FATAL_FAILURE(run_cell_axis(t, "magnet_scale", "[0.999, 1.0]", &out));
  const ResultsFile f = read_results(out.string());
  EXPECT_EQ(column(f, "cell_status").values, (std::vector<double>{2, 0}));
  EXPECT_EQ(column(f, "cell_controller").values, (std::vector<double>{0, 1}));
  EXPECT_EQ(column(f, "cell_lo").values[1], 0.999);
  const double lo = column(f, "cell_x_L_certified").values[1], hi = column(f, "cell_x_H_certified").values[1];
  EXPECT_GT(lo, 0.0);
  EXPECT_GT(hi, 0.0);
  EXPECT_LE(lo, column(f, "x_L_certified").values[1]);
  EXPECT_LE(hi, column(f, "x_H_certified").values[1]);
  EXPECT_NE(column(f, "cell_proof").texts[1].find("magnet_scale k in [0.999, 1]"), std::string::npos);
  EXPECT_EQ(column(f, "status").values, (std::vector<double>{0, 0}));
}

TEST(CellSweepRefusals, AServoParameterCellIsRefusedWithItsReason) {
  TempDir t;
  fs::path out;
  ASSERT_NO_FATAL_FAILURE(run_cell_axis(t, "zeta", "[0.69, 0.7]", &out));
  const ResultsFile f = read_results(out.string());
  EXPECT_EQ(column(f, "cell_status").values, (std::vector<double>{2, 1}));
  EXPECT_EQ(column(f, "cell_controller").values, (std::vector<double>{0, 1}));
  EXPECT_EQ(column(f, "cell_lo").values[1], 0.69);
  EXPECT_TRUE(std::isnan(column(f, "cell_x_L_certified").values[1]));
  EXPECT_TRUE(std::isnan(column(f, "cell_x_H_certified").values[1]));
  const std::string why = column(f, "cell_reason").texts[1];
  EXPECT_NE(why.find("zeta is held at the point's value"), std::string::npos) << why;
  EXPECT_NE(why.find("viscosity, radius, slew_rate and magnet_scale"), std::string::npos) << why;
  EXPECT_EQ(column(f, "status").values, (std::vector<double>{0, 0}));
  // info counts the cells' states from the file's legend.
  std::string info;
  ASSERT_EQ(run_cli("info " + quote(out.string()), t.path / "err", &info).status, 0);
  EXPECT_NE(info.find("cell_status"), std::string::npos) << info;
  EXPECT_NE(info.find("refused 1"), std::string::npos) << info;
  EXPECT_NE(info.find("cells refused: 1"), std::string::npos) << info;
  EXPECT_NE(info.find("point 1: cell zeta"), std::string::npos) << info;
}

TEST(CellSweepRefusals, ConfigsWithoutOneCellAxisAndOtherCommandsAreRefused) {
  TempDir t;
  const std::string head = "[controller]\nbeta = 1e-6\n[roa]\ncertify_cells = true\n";
  write(t.path / "media.toml", head + "[[sweep.axis]]\nkey = \"medium\"\nvalues = [\"vacuum\", \"soybean_oil\"]\n");
  CliResult r = run_cli("run " + quote((t.path / "media.toml").string()) + " --quiet -o " +
                            quote((t.path / "m.h5").string()),
                        t.path / "err");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("media.toml:4: [roa] certify_cells"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no axis of a real-valued model parameter"), std::string::npos) << r.err;
  write(t.path / "two.toml", head + "[[sweep.axis]]\nkey = \"slew_rate\"\nvalues = [40, 60]\n"
                                    "[[sweep.axis]]\nkey = \"radius\"\nvalues = [0.4, 0.5]\n");
  r = run_cli("run " + quote((t.path / "two.toml").string()) + " --quiet -o " + quote((t.path / "t.h5").string()),
              t.path / "err");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("cells lie along one axis"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("slew_rate, radius"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(t.path / "m.h5") || fs::exists(t.path / "t.h5"));
  // One point has no adjacent axis values: roa points to --cell.
  r = run_cli("roa --beta 1e-6 --certify-cells", t.path / "err");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--certify-cells applies only to sweeps"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--cell NAME=LO:HI"), std::string::npos) << r.err;
}

// The documented tables (docs/schema.md, generated from cell_json_keys and cell_columns) are
// those of the code: the JSON object's keys in order, and the columns only with certify_cells.
TEST(CellSweepSchema, TheDocumentedKeysAndColumnsAreTheCodes) {
  const ModelSpec& spec = find_model("pm_levitation");
  CellResult c;
  c.cell = {CellRange{"slew_rate", 0.04, 0.06}};
  std::vector<std::string> keys, documented;
  const nlohmann::ordered_json j = cell_json(spec, c);
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  for (const CellJsonKey& k : cell_json_keys(spec)) documented.push_back(k.key);
  EXPECT_EQ(keys, documented);
  SolveSettings st = default_settings(spec);
  for (const ResultColumn& col : result_schema(spec, st).columns) EXPECT_NE(col.name.rfind("cell_", 0), 0u) << col.name;
  st.certify_cells = true;
  st.cell_axis = "slew_rate";
  std::vector<std::string> cells;
  for (const ResultColumn& col : result_schema(spec, st).columns)
    if (col.name.rfind("cell_", 0) == 0) {
      cells.push_back(col.name);
      EXPECT_TRUE(col.views & kViewFile) << col.name;
    }
  EXPECT_EQ(cells, (std::vector<std::string>{"cell_lo", "cell_hi", "cell_x_L_certified", "cell_x_H_certified",
                                             "cell_controller", "cell_status", "cell_reason", "cell_proof",
                                             "cell_pieces", "cell_boxes", "cell_wall_time"}));
  const ResultSchema schema = result_schema(spec, st);
  const ResultColumn* lo = schema.find("cell_lo");
  ASSERT_NE(lo, nullptr);
  EXPECT_EQ(lo->unit, "m/s");
  EXPECT_EQ(lo->display_unit, "mm/s");
  ASSERT_NE(schema.find("cell_x_L_certified"), nullptr);
  EXPECT_TRUE(schema.find("cell_x_L_certified")->lower_bound);
}

}  // namespace
}  // namespace roasweep
