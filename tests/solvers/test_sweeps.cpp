// Sweeps (issue 14): the grid, the rows against physics and against separate runs, failures in
// rows, shards and their merge, the files, and a stopped sweep resumed.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <functional>

#include "../common/TestSupport.hpp"
#include "granflow/ExactCoefficients.hpp"
#include "granflow/solvers/Chute.hpp"
#include "granflow/solvers/SweepFiles.hpp"
#include "granflow/solvers/Sweeps.hpp"

using namespace granflow;
using namespace granflow::solvers;

namespace {

const char* kPaper = "[material]\nphi_deg = 20.0\n[chute]\nhalf_width_d = 10.0\n";

SweepPlan chute_plan(std::vector<std::string> vary, std::vector<std::string> sets = {}) {
    std::vector<SweepAxis> axes;
    for (const auto& v : vary) axes.push_back(parse_vary(v));
    return make_sweep_plan("chute", kPaper, "<test>", sets, axes);
}

// f must throw a granflow::Error whose message holds every one of `says`.
void expect_error_with(const std::function<void()>& f, const std::vector<std::string>& says) {
    try {
        f();
        ADD_FAILURE() << "no error; expected one saying: " << says.front();
    } catch (const Error& e) {
        for (const auto& w : says) EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << w << " in: " << e.what();
    }
}

double number(const SweepRow& r, const std::string& key) { return r.values.at(key).get<double>(); }

}  // namespace

TEST(Sweeps, RangesAreLinspaceAndGeomspaceWithExactEnds) {
    const SweepAxis lin = parse_vary("chute.half_width_d=5:50:10");
    ASSERT_EQ(lin.numbers.size(), 10u);
    for (std::size_t i = 0; i < 10; ++i) EXPECT_NEAR(lin.numbers[i], 5 + 5.0 * static_cast<double>(i), 1e-13);
    EXPECT_EQ(lin.numbers.back(), 50.0);
    const SweepAxis log = parse_vary("shear.shear_rate=0.1:1000:5:log");
    ASSERT_EQ(log.numbers.size(), 5u);
    for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(log.numbers[i], std::pow(10.0, -1.0 + static_cast<double>(i)), 1e-12 * log.numbers[i]);
    EXPECT_EQ(log.values.back(), "1000");  // the shortest text that reads back
    const SweepAxis words = parse_vary("model.average=first-order, full");
    EXPECT_EQ(words.values, (std::vector<std::string>{"first-order", "full"}));
    EXPECT_TRUE(words.numbers.empty());
    const SweepAxis arrays = parse_vary("shear.sweep_nu=[0.8, 0.85, 3],[0.7, 0.8, 5]");
    EXPECT_EQ(arrays.values, (std::vector<std::string>{"[0.8, 0.85, 3]", "[0.7, 0.8, 5]"}));
}

TEST(Sweeps, BadVarySpecsAreRefusedWithTheirReason) {
    expect_error_with([] { parse_vary("chute.half_width_d"); }, {"--vary", "no '='"});
    expect_error_with([] { parse_vary("half_width_d=1,2"); }, {"section.key"});
    expect_error_with([] { parse_vary("chute.half_width_d=5:50:0"); }, {"count", "[1, 1e6]"});
    expect_error_with([] { parse_vary("chute.half_width_d=5:50:2.5"); }, {"count"});
    expect_error_with([] { parse_vary("chute.half_width_d=0:50:3:log"); }, {"log", "start > 0"});
    expect_error_with([] { parse_vary("chute.half_width_d=5:50:3:lin"); }, {"'log'"});
    expect_error_with([] { parse_vary("chute.half_width_d=1,,2"); }, {"empty value"});
    expect_error_with([] { parse_vary("model.table=\"a,b"); }, {"unclosed"});
    // Before any case runs: an unknown key, a value out of its own range, a key twice.
    expect_error_with([] { chute_plan({"chute.width=1,2"}); }, {"--vary chute.width=1", "unknown key"});
    expect_error_with([] { chute_plan({"chute.nu_wall=0.86,1.5"}); }, {"chute.nu_wall = 1.5", "(0, 1)"});
    expect_error_with([] { chute_plan({"chute.nu_wall=0.86", "chute.nu_wall=0.87"}); }, {"twice"});
    expect_error_with([] { parse_shard("0/3"); }, {"--shard", "1 <= K <= N"});
    expect_error_with([] { parse_shard("4/3"); }, {"--shard"});
}

TEST(Sweeps, CasesAreTheCartesianProductWithTheLastAxisFastest) {
    const SweepPlan p = chute_plan({"chute.half_width_d=5,10", "chute.nu_wall=0.85,0.86,0.87"});
    ASSERT_EQ(p.size(), 6u);
    const char* b[] = {"5", "5", "5", "10", "10", "10"};
    const char* nu[] = {"0.85", "0.86", "0.87", "0.85", "0.86", "0.87"};
    for (std::size_t i = 0; i < 6; ++i)
        EXPECT_EQ(p.case_overrides(i), (std::vector<std::string>{std::string("chute.half_width_d=") + b[i],
                                                                   std::string("chute.nu_wall=") + nu[i]}));
}

// Every row obeys the chute's momentum balance: the wall carries the weight of the half-width,
// a tan(delta) = rho_s g nu_mean b (4.4 integrated from the centre, with 4.7 at the wall), at
// the row's own b and delta; and a row is what a separate run of its scene gives.
TEST(Sweeps, EveryRowCarriesTheWeightOfItsOwnHalfWidth) {
    const SweepPlan p = chute_plan({"chute.half_width_d=5:40:8", "chute.wall_friction_deg=18.7,18.8,18.88"});
    SweepOptions o;
    o.threads = 2;
    const SweepOutcome r = run_sweep(p, o);
    ASSERT_TRUE(r.complete);
    ASSERT_EQ(r.rows.size(), 24u);
    const auto& m = p.base.material;
    for (const auto& row : r.rows) {
        ASSERT_EQ(row.status, "ok") << row.error;
        const auto v = case_values(p.axes, static_cast<std::size_t>(row.index));
        const double b = std::stod(v[0]) * m.d, delta = std::stod(v[1]) * M_PI / 180;
        EXPECT_NEAR(number(row, "a_Pa") * std::tan(delta) / (m.rho_s * p.base.chute.g * number(row, "nu_mean") * b), 1.0,
                    1e-8)
            << "case " << row.index;
        EXPECT_EQ(number(row, "half_width_d"), std::stod(v[0]));
    }
    Scene s = p.base;
    apply_overrides(s, p.case_overrides(17));
    const ChuteResult single = run_chute(s);
    EXPECT_EQ(number(r.rows[17], "u_center_minus_us"), single.run.solution.u_minus_us.front());
    EXPECT_EQ(number(r.rows[17], "error_estimate"), single.run.error_estimate);
}

TEST(Sweeps, AFailedCaseRecordsItsErrorAndTheSweepGoesOn) {
    const SweepPlan p = chute_plan({"chute.wall_friction_deg=18,18.8,25"});
    const SweepOutcome r = run_sweep(p, {});
    ASSERT_EQ(r.rows.size(), 3u);
    EXPECT_EQ(r.rows[0].status, "failed");
    EXPECT_EQ(r.rows[0].error_kind, "BadInput");
    EXPECT_NE(r.rows[0].error.find("chute.wall_friction_deg = 18 is outside"), std::string::npos) << r.rows[0].error;
    EXPECT_EQ(r.rows[1].status, "ok");
    EXPECT_EQ(r.rows[2].status, "failed");
    EXPECT_NE(r.rows[2].error.find("arctan(sin phi)"), std::string::npos) << r.rows[2].error;
    const auto cols = sweep_columns(p.axes, r.rows);
    const auto a = std::find_if(cols.begin(), cols.end(), [](const SweepColumn& c) { return c.name == "a_Pa"; });
    ASSERT_NE(a, cols.end());
    EXPECT_TRUE(std::isnan(a->numbers[0]));
    EXPECT_GT(a->numbers[1], 0);
}

TEST(Sweeps, ShardsPartitionTheCasesAndMergeChecksThem) {
    const SweepPlan p = chute_plan({"chute.half_width_d=5:20:7"});
    std::vector<SweepFile> parts;
    for (int k = 1; k <= 3; ++k) {
        SweepOptions o;
        o.shard = {k, 3};
        SweepFile f = sweep_header(p, o.shard);
        f.rows = run_sweep(p, o).rows;
        f.path = "shard" + std::to_string(k);
        for (const auto& row : f.rows) EXPECT_EQ(row.index % 3, k - 1);
        parts.push_back(f);
    }
    const SweepFile m = merge_sweeps(parts);
    ASSERT_EQ(m.rows.size(), 7u);
    for (std::size_t i = 0; i < 7; ++i) EXPECT_EQ(m.rows[i].index, static_cast<std::int64_t>(i));
    expect_error_with([&] { merge_sweeps({parts[0], parts[2]}); }, {"2 of 7 cases", "(1, 4)"});
    expect_error_with([&] { merge_sweeps({parts[0], parts[1], parts[1]}); }, {"case 1 is in both"});
    SweepFile other = parts[1];
    other.fingerprint = chute_plan({"chute.half_width_d=5:20:7"}, {"chute.nu_wall=0.87"}).fingerprint;
    expect_error_with([&] { merge_sweeps({parts[0], other, parts[2]}); }, {"another sweep"});
}

TEST(Sweeps, FilesHoldEveryRowAndReadBackWhole) {
    test::TempDir dir;
    const SweepPlan p = chute_plan({"chute.wall_friction_deg=18,18.8", "model.average=first-order,full"});
    const SweepOutcome r = run_sweep(p, {});
    {
        OutputSet out(dir.path.string());
        write_sweep(out, sweep_header(p, {}), r.rows);
        out.commit();
    }
    const SweepFile f = read_sweep((dir.path / "sweep.h5").string());
    EXPECT_EQ(f.fingerprint, p.fingerprint);
    EXPECT_EQ(f.cases, 4);
    EXPECT_TRUE(f.complete);
    ASSERT_EQ(f.rows.size(), r.rows.size());
    for (std::size_t i = 0; i < f.rows.size(); ++i) {
        EXPECT_EQ(f.rows[i].status, r.rows[i].status);
        EXPECT_EQ(f.rows[i].error, r.rows[i].error);
        EXPECT_EQ(f.rows[i].values, r.rows[i].values);
    }
    // The CSV quotes what holds a comma or a quote (RFC 4180), and a row is one line.
    EXPECT_EQ(sweep_csv({{"x", true, {}, {"a,b \"c\""}}}), "x\n\"a,b \"\"c\"\"\"\n");
    std::ifstream csv(dir.path / "sweep.csv");
    std::string line;
    int lines = 0;
    while (std::getline(csv, line)) ++lines;
    EXPECT_EQ(lines, 5);
}

TEST(Sweeps, ADamagedSweepFileIsAnErrorNamingIt) {
    test::TempDir dir;
    const SweepPlan p = chute_plan({"chute.half_width_d=5,10"});
    {
        OutputSet out(dir.path.string());
        write_sweep(out, sweep_header(p, {}), run_sweep(p, {}).rows);
        out.commit();
    }
    const auto path = (dir.path / "sweep.h5").string();
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
    expect_error_with([&] { read_sweep(path); }, {"sweep file '" + path + "'"});
    std::ofstream(path, std::ios::trunc) << "case,status\n0,ok\n";
    expect_error_with([&] { read_sweep(path); }, {"sweep file", "HDF5"});
}

// A sweep stopped part-way keeps what finished; resumed from those rows it ends with what one
// uninterrupted run gives, on 1 thread or 2.
TEST(Sweeps, AStoppedSweepResumesToTheUninterruptedResult) {
    const SweepPlan p = chute_plan({"chute.half_width_d=5:60:12", "chute.nu_wall=0.855,0.86"});
    SweepOptions whole;
    whole.threads = 1;
    const SweepOutcome ref = run_sweep(p, whole);
    std::atomic<bool> stop{false};
    SweepOptions part;
    part.threads = 2;
    part.stop = &stop;
    stop = true;  // stops before any case: nothing is lost, nothing is run twice
    const SweepOutcome none = run_sweep(p, part);
    EXPECT_FALSE(none.complete);
    EXPECT_TRUE(none.rows.empty());
    SweepOptions some;
    some.threads = 2;
    some.done = {ref.rows.begin(), ref.rows.begin() + 9};
    const SweepOutcome rest = run_sweep(p, some);
    EXPECT_TRUE(rest.complete);
    EXPECT_EQ(rest.ran, ref.rows.size() - 9);
    ASSERT_EQ(rest.rows.size(), ref.rows.size());
    for (std::size_t i = 0; i < ref.rows.size(); ++i) {
        EXPECT_EQ(rest.rows[i].index, ref.rows[i].index);
        EXPECT_EQ(rest.rows[i].values, ref.rows[i].values);
    }
    SweepOptions wrong;
    wrong.shard = {2, 2};
    wrong.done = {ref.rows[0]};
    expect_error_with([&] { run_sweep(p, wrong); }, {"case 0", "not in this sweep's shard 2/2"});
}

// The coefficients problem: the table's rows against the exact (Carlson) evaluation, a second
// method, within each row's own error estimate; and (3.5)'s ratio (A D)^1/2.
TEST(Sweeps, CoefficientRowsAgreeWithTheExactEvaluationWithinTheirEstimate) {
    const SweepPlan p = make_sweep_plan("coefficients", kPaper, "<test>", {}, {parse_vary("material.phi_deg=5:85:9")});
    const SweepOutcome r = run_sweep(p, {});
    ASSERT_EQ(r.rows.size(), 9u);
    for (const auto& row : r.rows) {
        ASSERT_EQ(row.status, "ok") << row.error;
        const double phi = number(row, "phi_deg");
        const Coefficients x = exact_coefficients(phi).value;
        for (auto [key, want] : {std::pair{"A", x.A}, {"A_normal", x.A_normal}, {"B", x.B}, {"D", x.D}}) {
            const double err = number(row, std::string("error.") + key);
            EXPECT_LE(std::fabs(number(row, key) - want), err + 1e-15 * std::fabs(want)) << key << " at " << phi;
            EXPECT_LT(err, 1e-10 * std::fabs(want)) << key << " at " << phi;
        }
        EXPECT_NEAR(number(row, "stress_ratio"), std::sqrt(x.A * x.D), 1e-12);
    }
}
