// Loop closures in the local relaxation (graph/relaxation.h): a new edge whose ends were far apart in
// the graph closes a loop that a small window with a fixed ring cannot absorb without distorting
// itself. iSAM's reasoning: the estimates a loop closure changes are those of the whole loop, so the
// loop (the shortest other path between the edge's ends plus window_hops around it) is solved as one
// window, headings first, or the batch is run from the heading-first start. The check itself is a breadth-first search
// bounded by loop_closure_hops, independent of the graph's size.
#include <algorithm>
#include <string>
#include <utility>
#include <unordered_map>
#include <vector>

#include "view_graph_nav/core/errors.h"
#include "view_graph_nav/graph/embedding.h"
#include "view_graph_nav/graph/relaxation.h"
#include "relaxation_detail.h"

namespace vgn {
namespace {

using Edges = std::vector<std::pair<NodeId, NodeId>>;

bool isAnyOf(NodeId u, NodeId w, const Edges& edges) {
  for (const auto& [a, b] : edges) {
    if ((u == a && w == b) || (u == b && w == a)) return true;
  }
  return false;
}

// Whether the edge u–w is a step of the loop check: it carries a pose relation or a heading measurement
// (or u has neither, a graph of triplets only). The two-hop triplets of the pose-graph import link nodes
// two edges apart; counted as steps they would halve every distance and hide loop closures.
bool measuredLink(const ViewGraph& graph, NodeId u, NodeId w) {
  const std::vector<int>& relations = graph.poseRelationsOf(u);
  const std::vector<int>& headings = graph.headingsOf(u);
  if (relations.empty() && headings.empty()) return true;
  for (int r : relations) {
    const PoseRelation& p = graph.poseRelations()[static_cast<std::size_t>(r)];
    if (p.from == w || p.to == w) return true;
  }
  for (int h : headings) {
    const HeadingMeasurement& m = graph.headings()[static_cast<std::size_t>(h)];
    if (m.from == w || m.to == w) return true;
  }
  return false;
}

// Breadth-first from a without the edges `avoid`, to max_hops edges (unbounded when max_hops < 0).
// Returns the path a … b (empty when b is not reached) and sets *exhausted when the search ran out of
// nodes before the bound.
std::vector<NodeId> pathAvoiding(const ViewGraph& graph, NodeId a, NodeId b, const Edges& avoid, int max_hops,
                                 bool* exhausted) {
  std::unordered_map<NodeId, std::pair<NodeId, int>> parent{{a, {a, 0}}};  // node → (parent, depth)
  std::vector<NodeId> queue{a};
  *exhausted = true;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const NodeId u = queue[head];
    const int d = parent[u].second;
    if (max_hops >= 0 && d >= max_hops) {
      *exhausted = false;
      continue;
    }
    for (NodeId w : graph.neighbours(u)) {
      if (isAnyOf(u, w, avoid) || !measuredLink(graph, u, w) || !parent.emplace(w, std::make_pair(u, d + 1)).second) {
        continue;
      }
      if (w == b) {
        std::vector<NodeId> path{b};
        for (NodeId p = u; p != a; p = parent[p].first) path.push_back(p);
        path.push_back(a);
        *exhausted = false;
        return path;
      }
      queue.push_back(w);
    }
  }
  return {};
}

// hopsAvoidingEdge without the edges `avoid` (which include {a, b}).
int hopsAvoiding(const ViewGraph& graph, NodeId a, NodeId b, const Edges& avoid, int max_hops) {
  // From both ends: a new node hanging off the graph by this edge is found a bridge at once from its
  // own side, where the search from the other side would run to the bound through the old graph.
  bool exhausted = false;
  if (graph.neighbours(a).size() > graph.neighbours(b).size()) std::swap(a, b);
  const std::vector<NodeId> path = pathAvoiding(graph, a, b, avoid, max_hops, &exhausted);
  if (!path.empty()) return static_cast<int>(path.size()) - 1;
  if (exhausted) return -1;
  pathAvoiding(graph, b, a, avoid, max_hops, &exhausted);
  return exhausted ? -1 : max_hops + 1;
}

}  // namespace

int hopsAvoidingEdge(const ViewGraph& graph, NodeId a, NodeId b, int max_hops) {
  if (!graph.hasNode(a) || !graph.hasNode(b) || a == b || max_hops < 0) {
    throw InvalidArgument("hopsAvoidingEdge: needs two distinct known nodes and max_hops >= 0");
  }
  return hopsAvoiding(graph, a, b, {{a, b}}, max_hops);
}

namespace relaxation_detail {

bool escalateLoopClosures(ViewGraph* graph, const std::vector<std::pair<NodeId, NodeId>>& new_edges,
                          const RelaxationOptions& options, RelaxationReport* report) {
  for (const auto& [a, b] : new_edges) {
    if (!graph->hasNode(a) || !graph->hasNode(b) || a == b) {
      throw InvalidArgument("relaxLocally: a new edge needs two distinct known nodes");
    }
  }
  // The new edges as if added one by one: each is checked in the graph without itself and the later
  // ones, so a new node joining two far-apart nodes closes one loop (with its second edge).
  std::vector<NodeId> loop;
  for (std::size_t e = 0; e < new_edges.size(); ++e) {
    const auto [a, b] = new_edges[e];
    const Edges avoid(new_edges.begin() + static_cast<std::ptrdiff_t>(e), new_edges.end());
    if (hopsAvoiding(*graph, a, b, avoid, options.loop_closure_hops) <= options.loop_closure_hops) continue;
    ++report->escalations;
    if (options.loop_closure_action == LoopClosureAction::kBatch) {
      loop.clear();
      break;
    }
    bool exhausted = false;
    const std::vector<NodeId> path = pathAvoiding(*graph, a, b, avoid, -1, &exhausted);
    if (path.empty()) {  // a bridge after all (the graph beyond the bound was not connected): no loop
      --report->escalations;
      continue;
    }
    loop.insert(loop.end(), path.begin(), path.end());
  }
  if (report->escalations == 0) return false;
  std::vector<NodeId> free_nodes;
  if (options.loop_closure_action == LoopClosureAction::kLoopWindow) {
    free_nodes = nodesWithinHops(*graph, loop, options.window_hops);
  }
  if (options.loop_closure_action == LoopClosureAction::kBatch ||
      static_cast<int>(free_nodes.size()) > options.window_max_free_nodes) {
    EmbeddingOptions batch = options.embedding;
    batch.initialise_from_headings = true;  // the loop turns the legs: headings first, positions from them
    batch.max_iterations = options.loop_max_iterations;
    const SolveReport r = solveTripletBatch(graph, batch);
    report->node_updates += graph->nodeCount();
    report->capped = report->capped || !r.converged;
    return true;
  }
  const RelaxationReport r = solveGrowingWindow(graph, loop, options.window_hops, options.loop_max_iterations,
                                                WindowOrder::kHeadingsFirst, options);
  report->node_updates += r.node_updates;
  report->total_move_m += r.total_move_m;
  report->capped = report->capped || r.capped;
  return true;
}

}  // namespace relaxation_detail
}  // namespace vgn
