// Embedding benchmarks (paper §3, notes §3–4).
//
// 1. RelaxNewMeasurement/<rows>/<cols>: local relaxation (eq. 19) time per new measurement on
//    synthetic grid view graphs of 100, 1 000 and 10 000 nodes, each batch-solved to its optimum first.
//    Every iteration adds one new noisy traversal i → j → k of the grid (a triplet and the heading
//    change j → k) and relaxes from k; every 20 measurements the graph is reset to the optimum
//    (untimed). Target: ≤ 2 ms per measurement, and the 10 000-node graph at most 2× the 100-node one
//    (the relaxation only touches the neighbourhood of the new measurement).
//    The third argument selects the node-by-node sweep (0) or the Ceres window (1, relaxWindow); the
//    fourth (1) passes the traversal's edges as new, so that each call pays the loop-closure check.
// 2. PoseGraph/<file>/<method>: the real pose graphs intel.g2o, manhattan.g2o and ring.g2o through
//    the three methods — the SE(2) baseline (eq. 9), the triplet batch (eqs 10 + 18) and incremental
//    local relaxation (nodes arriving in id order, each relaxed as it is added) — with χ² in g2o's
//    convention (reference optima: intel 45.005, manhattan 3549.04, ring 11.163; ring's ground truth
//    also gives an RMS position error). The triplet batch runs twice: with the first-order variances
//    of eqs 12/14 and with the exact (second-order) ones (EmbeddingOptions::second_order_variance),
//    and a third time extended (poseGraphEmbeddingOptions: leg-length terms, measurement variance floor,
//    heading-first start; on the import of poseGraphImportOptions, with two-hop triplets, as the Ceres
//    window replays). The replays: the node sweep and the window as they are, and with the
//    loop-closure check (RelaxationOptions::loop_closure_hops, here VGN_LOOP_HOPS or 8) escalating to
//    the loop's window (also with RelaxationOptions::window_wildfire_m = 1 cm) or to the batch;
//    counters escalations, us_per_node (mean relaxation time per arriving node) and max_ms_per_node.
//    Every method reports rms_vs_se2_m (RMS distance to the SE(2) optimum after rigid alignment) and
//    time_vs_se2 (batch methods: the median over 7 rounds of its time over that of an SE(2) solve run
//    just before it; replays: their time over the median SE(2) time); with ground truth also
//    rms_ratio_se2 (its RMS error over SE(2)'s). Targets: ratio ≤ 1.25, time ≤ 3×. Every method solves
//    to the pose graphs' tolerance (poseGraphSe2Options: |Δcost| ≤ 1e-9·cost).
//    The data folder is the first argument left after the benchmark flags, else the environment
//    variable VGN_POSEGRAPH_DIR, else /work/shared/data/posegraph; a missing file skips that
//    benchmark with an error message.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "view_graph_nav/core/random.h"
#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/relaxation.h"
#include "view_graph_nav/graph/embedding_costs.h"
#include "view_graph_nav/graph/pose_graph.h"
#include "view_graph_nav/graph/synthetic_graph.h"
#include "view_graph_nav/graph/view_graph_io.h"

namespace vgn {
namespace {

// ---------------------------------------------------------------------------------------------------
// 1. Local relaxation per new measurement.

struct GridFixture {
  GridGraphOptions options;
  SyntheticViewGraph synthetic;
  ViewGraph optimum;  // the batch optimum of the synthetic measurements
  ViewGraph graph;    // optimum plus the benchmark's new measurements since the last reset
  std::vector<std::vector<NodeId>> adjacent;
  Random rng{20070601};
};

GridFixture& gridFixture(int rows, int cols) {
  static std::map<std::pair<int, int>, std::unique_ptr<GridFixture>> fixtures;
  auto& slot = fixtures[{rows, cols}];
  if (!slot) {
    slot = std::make_unique<GridFixture>();
    slot->options.rows = rows;
    slot->options.cols = cols;
    slot->options.seed = 7;
    slot->synthetic = makeGridViewGraph(slot->options);
    slot->optimum = slot->synthetic.makeGraph(slot->synthetic.truth);
    solveTripletBatch(&slot->optimum);  // start at the optimum of the existing measurements
    slot->graph = slot->optimum;
    slot->adjacent.resize(slot->synthetic.truth.size());
    for (const auto& e : slot->synthetic.edges) {
      slot->adjacent[static_cast<std::size_t>(e.first)].push_back(e.second);
      slot->adjacent[static_cast<std::size_t>(e.second)].push_back(e.first);
    }
  }
  return *slot;
}

void BM_RelaxNewMeasurement(benchmark::State& state) {
  GridFixture& f = gridFixture(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const std::vector<Pose2>& truth = f.synthetic.truth;
  const double st2 = f.options.heading_sigma_per_sqrt_m * f.options.heading_sigma_per_sqrt_m;
  long updates = 0, capped = 0, count = 0;
  RelaxationOptions relax;
  relax.method = state.range(2) == 0 ? RelaxationMethod::kNodeSweep : RelaxationMethod::kWindow;
  // loop = 1: the traversal's two edges are passed as new, so every call pays the loop-closure check
  // (on a grid they close 4-edge loops: no escalation).
  const bool loop_check = state.range(3) != 0;
  if (loop_check) relax.loop_closure_hops = 8;
  long escalations = 0;
  for (auto _ : state) {
    // Every kReset measurements the graph goes back to the optimum (untimed), so that all sizes see the
    // same measurement density; otherwise the 100-node graph would gain dozens of triplets per node.
    constexpr int kReset = 20;
    if (++count % kReset == 0) {
      state.PauseTiming();
      f.graph = f.optimum;
      state.ResumeTiming();
    }
    // A new traversal i → j → k (k may be i: go and return), noisy from the model's covariance.
    const NodeId j = f.rng.uniformInt(0, f.graph.nodeCount() - 1);
    const auto& adj = f.adjacent[static_cast<std::size_t>(j)];
    const NodeId i = adj[static_cast<std::size_t>(f.rng.uniformInt(0, static_cast<int>(adj.size()) - 1))];
    const NodeId k = adj[static_cast<std::size_t>(f.rng.uniformInt(0, static_cast<int>(adj.size()) - 1))];
    TripletMeasurement m =
        modelTriplet(truth[static_cast<std::size_t>(i)], truth[static_cast<std::size_t>(j)],
                     truth[static_cast<std::size_t>(k)], i, j, k, f.options);
    const Eigen::VectorXd e = sampleGaussian(m.covariance, &f.rng);
    m.x_j += e.head<2>();
    m.x_k += e.tail<2>();
    HeadingMeasurement h;
    h.from = j;
    h.to = k;
    const Pose2& pj = truth[static_cast<std::size_t>(j)];
    const Pose2& pk = truth[static_cast<std::size_t>(k)];
    h.variance_rad2 = st2 * (pk.position() - pj.position()).norm();
    h.delta_rad = wrapAngle(pk.theta - pj.theta + f.rng.gaussian(std::sqrt(h.variance_rad2)));
    f.graph.addTriplet(m);
    f.graph.addHeading(h);
    const RelaxationReport r =
        loop_check ? relaxLocally(&f.graph, k, relax, {{i, j}, {j, k}}) : relaxLocally(&f.graph, k, relax);
    updates += r.node_updates;
    capped += r.capped ? 1 : 0;
    escalations += r.escalations;
  }
  state.counters["nodes"] = f.graph.nodeCount();
  state.counters["updates_per_meas"] =
      benchmark::Counter(static_cast<double>(updates), benchmark::Counter::kAvgIterations);
  state.counters["capped_frac"] =
      benchmark::Counter(static_cast<double>(capped), benchmark::Counter::kAvgIterations);
  state.counters["escalations"] = static_cast<double>(escalations);
}
BENCHMARK(BM_RelaxNewMeasurement)
    ->ArgNames({"rows", "cols", "window", "loop"})
    ->Args({10, 10, 0, 0})
    ->Args({25, 40, 0, 0})
    ->Args({100, 100, 0, 0})
    ->Args({10, 10, 1, 0})
    ->Args({25, 40, 1, 0})
    ->Args({100, 100, 1, 0})
    ->Args({10, 10, 1, 1})
    ->Args({25, 40, 1, 1})
    ->Args({100, 100, 1, 1})
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(2.0);

// ---------------------------------------------------------------------------------------------------
// 3. View-graph files: a rows × cols synthetic grid with a 72-pixel snapshot per node, saved to text
//    (viewGraphToString) and loaded back (viewGraphFromString) — the writer's layout through the fast
//    reader, and the same text behind a comment line, which the fast reader leaves to yaml-cpp.
//    Target: 10 000 nodes well under a second.

const std::string& viewGraphText(int rows, int cols, ViewGraph* graph_out) {
  static std::map<std::pair<int, int>, std::pair<ViewGraph, std::string>> cache;
  auto& slot = cache[{rows, cols}];
  if (slot.second.empty()) {
    GridGraphOptions o;
    o.rows = rows;
    o.cols = cols;
    const SyntheticViewGraph s = makeGridViewGraph(o);
    Random rng(3);
    ViewGraph g;
    for (const Pose2& p : s.truth) {
      Snapshot snapshot;
      for (int i = 0; i < 72; ++i) snapshot.values.push_back(rng.uniform(0.0, 1.0));
      g.addNode(snapshot, p, p);
    }
    for (const PoseRelation& r : s.relations) g.addPoseRelation(r);
    for (const TripletMeasurement& t : s.triplets) g.addTriplet(t);
    for (const HeadingMeasurement& h : s.headings) g.addHeading(h);
    slot = {g, viewGraphToString(g)};
  }
  if (graph_out != nullptr) *graph_out = slot.first;
  return slot.second;
}

void BM_ViewGraphSave(benchmark::State& state) {
  ViewGraph g;
  viewGraphText(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), &g);
  std::size_t bytes = 0;
  for (auto _ : state) bytes = viewGraphToString(g).size();
  state.counters["nodes"] = g.nodeCount();
  state.counters["MB"] = static_cast<double>(bytes) / 1e6;
}
BENCHMARK(BM_ViewGraphSave)->ArgNames({"rows", "cols"})->Args({100, 100})->Unit(benchmark::kMillisecond);

void BM_ViewGraphLoad(benchmark::State& state) {
  ViewGraph g;
  const std::string& text = viewGraphText(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), &g);
  const std::string input = state.range(2) == 0 ? text : "# a comment: not the writer's layout\n" + text;
  bool equal = true;
  for (auto _ : state) {
    const ViewGraph loaded = viewGraphFromString(input);
    state.PauseTiming();
    equal = equal && loaded == g;
    state.ResumeTiming();
  }
  state.counters["nodes"] = g.nodeCount();
  state.counters["round_trip_equal"] = equal ? 1 : 0;
}
BENCHMARK(BM_ViewGraphLoad)
    ->ArgNames({"rows", "cols", "yaml"})
    ->Args({100, 100, 0})
    ->Args({100, 100, 1})
    ->Iterations(2)
    ->Unit(benchmark::kMillisecond);

// ---------------------------------------------------------------------------------------------------
// 2. Real pose graphs through the three methods.

std::string& dataDir() {
  static std::string dir = [] {
    const char* env = std::getenv("VGN_POSEGRAPH_DIR");
    return std::string(env != nullptr && *env != '\0' ? env : "/work/shared/data/posegraph");
  }();
  return dir;
}

// Incremental use of eq. 19: node v arrives with every measurement whose nodes are all ≤ v, starts at
// its predecessor's estimate composed with the odometry relation (v−1 → v) if there is one (else at
// the file's initial guess), and is relaxed, with the edges its measurements added as the new edges
// (the loop-closure check). Fills the summed and the largest per-measurement time, the updates, the
// capped calls and the escalations.
struct ReplayStats {
  double time_s = 0.0;
  double max_time_s = 0.0;
  long updates = 0;
  long capped = 0;
  long escalations = 0;
};

ViewGraph relaxIncrementally(const ViewGraph& full, const PoseGraph2D& pg, const RelaxationOptions& options,
                             ReplayStats* stats) {
  const int n = full.nodeCount();
  const std::size_t size = static_cast<std::size_t>(n);
  std::vector<std::vector<int>> relations_at(size), triplets_at(size), headings_at(size);
  for (std::size_t r = 0; r < full.poseRelations().size(); ++r) {
    const PoseRelation& p = full.poseRelations()[r];
    relations_at[static_cast<std::size_t>(std::max(p.from, p.to))].push_back(static_cast<int>(r));
  }
  // A triplet arrives with its last node; a two-hop triplet (i, j, k), whose j–k is no pose relation,
  // rests on the edges through a middle node v it does not name: it arrives no earlier than the latest
  // common neighbour of j and k (else the replay would add a link j–k before the loop that makes it).
  std::vector<std::vector<NodeId>> related(size);
  for (const PoseRelation& p : full.poseRelations()) {
    related[static_cast<std::size_t>(p.from)].push_back(p.to);
    related[static_cast<std::size_t>(p.to)].push_back(p.from);
  }
  for (auto& r : related) std::sort(r.begin(), r.end());
  for (std::size_t t = 0; t < full.triplets().size(); ++t) {
    const TripletMeasurement& m = full.triplets()[t];
    NodeId last = std::max(m.i, std::max(m.j, m.k));
    const auto& rj = related[static_cast<std::size_t>(m.j)];
    const auto& rk = related[static_cast<std::size_t>(m.k)];
    if (!std::binary_search(rj.begin(), rj.end(), m.k)) {
      for (NodeId v : rj) {
        if (std::binary_search(rk.begin(), rk.end(), v)) last = std::max(last, v);
      }
    }
    triplets_at[static_cast<std::size_t>(last)].push_back(static_cast<int>(t));
  }
  for (std::size_t h = 0; h < full.headings().size(); ++h) {
    const HeadingMeasurement& m = full.headings()[h];
    headings_at[static_cast<std::size_t>(std::max(m.from, m.to))].push_back(static_cast<int>(h));
  }
  ViewGraph g;
  *stats = ReplayStats{};
  std::vector<std::pair<NodeId, NodeId>> new_edges;
  for (int v = 0; v < n; ++v) {
    Pose2 start = pg.poses[static_cast<std::size_t>(v)];
    for (int r : relations_at[static_cast<std::size_t>(v)]) {
      const PoseRelation& p = full.poseRelations()[static_cast<std::size_t>(r)];
      if (p.from == v - 1 && p.to == v) start = compose(g.node(v - 1).pose, p.delta);
    }
    g.addNode(Snapshot{}, start);
    const std::size_t edges_before = g.edges().size();
    const std::size_t sv = static_cast<std::size_t>(v);
    for (int r : relations_at[sv]) g.addPoseRelation(full.poseRelations()[static_cast<std::size_t>(r)]);
    for (int t : triplets_at[sv]) g.addTriplet(full.triplets()[static_cast<std::size_t>(t)]);
    for (int h : headings_at[sv]) g.addHeading(full.headings()[static_cast<std::size_t>(h)]);
    new_edges.clear();
    for (std::size_t e = edges_before; e < g.edges().size(); ++e) {
      new_edges.emplace_back(g.edges()[e].a, g.edges()[e].b);
    }
    const RelaxationReport r = relaxLocally(&g, v, options, new_edges);
    stats->time_s += r.time_s;
    stats->max_time_s = std::max(stats->max_time_s, r.time_s);
    stats->updates += r.node_updates;
    stats->capped += r.capped ? 1 : 0;
    stats->escalations += r.escalations;
  }
  return g;
}

enum class Method {
  kSe2,
  kTripletBatch,
  kTripletBatchSecondOrder,
  kTripletBatchExtended,
  kRelaxation,
  kRelaxationWindow,
  kRelaxationThenBatch,
  kRelaxationLoopWindow,  // the window, loop closures escalated to the loop's window
  kRelaxationLoopWildfire,  // the same, windows grown while their boundary moves more than 1 cm
  kRelaxationLoopBatch,   // the window, loop closures escalated to the batch (heading-first start)
  kRelaxationSweepLoop    // the node sweep (paper's objective), loop closures to the loop's window
};

// The loop-closure bound of the replays: VGN_LOOP_HOPS, else 8.
int loopClosureHops() {
  const char* env = std::getenv("VGN_LOOP_HOPS");
  return env != nullptr && *env != '\0' ? std::atoi(env) : 8;
}

// RMS position error after the best rigid alignment (for ring.g2o, which has a ground-truth file).
double alignedRms(const std::vector<Pose2>& estimate, const std::vector<Pose2>& truth) {
  const std::size_t n = estimate.size();
  Eigen::Vector2d ce = Eigen::Vector2d::Zero(), ct = Eigen::Vector2d::Zero();
  for (std::size_t v = 0; v < n; ++v) {
    ce += estimate[v].position();
    ct += truth[v].position();
  }
  ce /= static_cast<double>(n);
  ct /= static_cast<double>(n);
  double c = 0.0, s = 0.0;
  for (std::size_t v = 0; v < n; ++v) {
    const Eigen::Vector2d a = estimate[v].position() - ce, b = truth[v].position() - ct;
    c += a.dot(b);
    s += a.x() * b.y() - a.y() * b.x();
  }
  const Eigen::Matrix2d r = rotation(std::atan2(s, c));
  double sum = 0.0;
  for (std::size_t v = 0; v < n; ++v) {
    sum += (r * (estimate[v].position() - ce) + ct - truth[v].position()).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(n));
}

// Every pose-graph solve of this bench: the pose graphs' tolerance, up to 500 iterations.
EmbeddingOptions benchOptions() {
  EmbeddingOptions o = poseGraphSe2Options();
  o.max_iterations = 500;
  return o;
}

// The SE(2) baseline's optimum and time on a file (computed once): the reference the methods are
// measured against — distance to its optimum, and the replays' time ratio (median of 5 solves).
struct Se2Reference {
  std::vector<Pose2> poses;
  double time_s = 0.0;
};
const Se2Reference& se2Reference(const std::string& file, const ViewGraph& imported) {
  static std::map<std::string, Se2Reference> cache;
  auto it = cache.find(file);
  if (it != cache.end()) return it->second;
  Se2Reference ref;
  std::vector<double> times;
  for (int run = 0; run < 5; ++run) {
    ViewGraph g = imported;
    times.push_back(solveSe2Batch(&g, benchOptions()).time_s);
    ref.poses = nodePoses(g);
  }
  std::sort(times.begin(), times.end());
  ref.time_s = times[2];
  return cache.emplace(file, ref).first->second;
}

// A batch method's time over the SE(2) baseline's, robust to a machine whose speed wanders (a shared
// VM's timings vary by ±20 % from one second to the next): kPairedRounds rounds, each the SE(2) solve and
// then the method's solve back to back on fresh copies of the graph; the median of the rounds' ratios.
constexpr int kPairedRounds = 7;
template <typename Solve>
double pairedTimeRatio(const ViewGraph& imported, Solve solve) {
  const EmbeddingOptions se2_options = benchOptions();
  std::vector<double> ratios;
  for (int round = 0; round < kPairedRounds; ++round) {
    ViewGraph a = imported, b = imported;
    const double se2 = solveSe2Batch(&a, se2_options).time_s;
    ratios.push_back(solve(&b) / se2);
  }
  std::sort(ratios.begin(), ratios.end());
  return ratios[kPairedRounds / 2];
}

void BM_PoseGraph(benchmark::State& state, const std::string& file, const std::string& truth_file,
                  Method method) {
  PoseGraph2D pg, truth;
  try {
    pg = readPoseGraph(dataDir() + "/" + file);
    if (!truth_file.empty()) truth = readPoseGraph(dataDir() + "/" + truth_file);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  // The paper's triplets for the paper's objective, the SE(2) baseline and the node sweep; the extended
  // objective (the extended batch and the Ceres windows) gets the extension's import (two-hop triplets).
  const bool extended_import = method == Method::kTripletBatchExtended || method == Method::kRelaxationWindow ||
                               method == Method::kRelaxationLoopWindow || method == Method::kRelaxationLoopWildfire ||
                               method == Method::kRelaxationLoopBatch;
  const ViewGraph imported =
      viewGraphFromPoseGraph(pg, extended_import ? poseGraphImportOptions() : PoseGraphImportOptions{});
  const EmbeddingOptions options = benchOptions();
  for (auto _ : state) {
    ViewGraph g = imported;
    double solve_time = 0.0;
    int iterations = 0;
    ReplayStats replay;
    bool converged = true;
    double paired_ratio = -1.0;  // batch methods: the median of the paired time ratios
    EmbeddingOptions objective_options = options;  // the weights Q_p is reported with
    switch (method) {
      case Method::kSe2: {
        const SolveReport r = solveSe2Batch(&g, options);
        solve_time = r.time_s;
        iterations = r.iterations;
        converged = r.converged;
        paired_ratio =
            pairedTimeRatio(imported, [&options](ViewGraph* h) { return solveSe2Batch(h, options).time_s; });
        break;
      }
      case Method::kTripletBatch:
      case Method::kTripletBatchSecondOrder:
      case Method::kTripletBatchExtended: {
        EmbeddingOptions o = options;
        if (method == Method::kTripletBatchExtended) {
          o = poseGraphEmbeddingOptions();
          o.max_iterations = options.max_iterations;
        }
        o.second_order_variance = method == Method::kTripletBatchSecondOrder;
        objective_options = o;
        const SolveReport r = solveTripletBatch(&g, o);
        solve_time = r.time_s;
        iterations = r.iterations;
        converged = r.converged;
        paired_ratio = pairedTimeRatio(imported, [&o](ViewGraph* h) { return solveTripletBatch(h, o).time_s; });
        break;
      }
      case Method::kRelaxation:
      case Method::kRelaxationWindow:
      case Method::kRelaxationThenBatch:
      case Method::kRelaxationLoopWindow:
      case Method::kRelaxationLoopWildfire:
      case Method::kRelaxationLoopBatch:
      case Method::kRelaxationSweepLoop: {
        RelaxationOptions relax;
        const bool loop = method == Method::kRelaxationLoopWindow || method == Method::kRelaxationLoopWildfire ||
                          method == Method::kRelaxationLoopBatch || method == Method::kRelaxationSweepLoop;
        if (method == Method::kRelaxationWindow || (loop && method != Method::kRelaxationSweepLoop)) {
          relax.method = RelaxationMethod::kWindow;
          relax.embedding = poseGraphEmbeddingOptions();
          relax.embedding.initialise_from_headings = false;  // incremental: no batch start
          objective_options = relax.embedding;
        }
        if (loop) {
          relax.loop_closure_hops = loopClosureHops();
          if (method == Method::kRelaxationLoopWildfire) relax.window_wildfire_m = 0.01;
          relax.loop_closure_action =
              method == Method::kRelaxationLoopBatch ? LoopClosureAction::kBatch : LoopClosureAction::kLoopWindow;
        }
        g = relaxIncrementally(imported, pg, relax, &replay);
        solve_time = replay.time_s;
        if (method == Method::kRelaxationThenBatch) {
          const SolveReport r = solveTripletBatch(&g, options);
          solve_time += r.time_s;
          iterations = r.iterations;
          converged = r.converged;
        }
        break;
      }
    }
    const std::vector<Pose2> poses = nodePoses(g);
    state.counters["chi2_g2o"] = g2oChi2(pg, poses);
    state.counters["chi2_initial"] = g2oChi2(pg);
    state.counters["Qp"] = positionObjective(g, objective_options);
    state.counters["Qr"] = headingObjective(g);
    state.counters["solve_s"] = solve_time;
    state.counters["iterations"] = iterations;
    state.counters["converged"] = converged ? 1 : 0;
    if (!truth.poses.empty()) state.counters["rms_vs_truth_m"] = alignedRms(poses, truth.poses);
    const Se2Reference& ref = se2Reference(file, imported);
    state.counters["rms_vs_se2_m"] = alignedRms(poses, ref.poses);
    state.counters["time_vs_se2"] = paired_ratio > 0.0 ? paired_ratio : solve_time / ref.time_s;
    if (!truth.poses.empty()) {
      state.counters["rms_ratio_se2"] = alignedRms(poses, truth.poses) / alignedRms(ref.poses, truth.poses);
    }
    if (replay.updates > 0) {
      state.counters["node_updates"] = static_cast<double>(replay.updates);
      state.counters["capped_calls"] = static_cast<double>(replay.capped);
      state.counters["escalations"] = static_cast<double>(replay.escalations);
      state.counters["us_per_node"] = 1e6 * replay.time_s / g.nodeCount();
      state.counters["max_ms_per_node"] = 1e3 * replay.max_time_s;
    }
  }
  state.counters["nodes"] = imported.nodeCount();
  state.counters["triplets"] = static_cast<double>(imported.triplets().size());
}

void registerPoseGraphBenchmarks() {
  const std::pair<const char*, Method> methods[] = {
      {"se2_batch", Method::kSe2},
      {"triplet_batch", Method::kTripletBatch},
      {"triplet_batch_2nd_order_var", Method::kTripletBatchSecondOrder},
      {"triplet_batch_extended", Method::kTripletBatchExtended},
      {"relaxation", Method::kRelaxation},
      {"relaxation_window", Method::kRelaxationWindow},
      {"relaxation+triplet_batch", Method::kRelaxationThenBatch},
      {"relaxation_window_loop", Method::kRelaxationLoopWindow},
      {"relaxation_window_loop_wildfire", Method::kRelaxationLoopWildfire},
      {"relaxation_window_loop_batch", Method::kRelaxationLoopBatch},
      {"relaxation_loop", Method::kRelaxationSweepLoop}};
  const std::pair<const char*, const char*> files[] = {
      {"intel.g2o", ""}, {"manhattan.g2o", ""}, {"ring.g2o", "ring_ground_truth.g2o"}};
  for (const auto& [file, truth_file] : files) {
    for (const auto& [name, method] : methods) {
      benchmark::RegisterBenchmark((std::string("PoseGraph/") + file + "/" + name).c_str(), BM_PoseGraph,
                                   std::string(file), std::string(truth_file), method)
          ->Iterations(1)
          ->Unit(benchmark::kMillisecond);
    }
  }
}

}  // namespace
}  // namespace vgn

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (argc > 1) vgn::dataDir() = argv[1];  // the first argument the benchmark library did not consume
  vgn::registerPoseGraphBenchmarks();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
