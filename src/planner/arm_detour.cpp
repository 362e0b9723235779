// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/planner/arm_detour.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/SVD>

#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/inverse_kinematics.hpp"
#include "dmpfield/kinematics/jacobian.hpp"
#include "dmpfield/kinematics/link_capsule.hpp"

namespace dmpfield {
namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr double kSelfMotionStep = 0.05;  // rad of joint-space arc between goal configurations
constexpr int kIkSeeds = 8;               // random IK seeds besides the measured q
constexpr int kDirectTries = 64;          // goal configurations tried by a straight edge first
constexpr double kMinEdgeStep = 1e-4;     // of an edge: a certified step shorter than this fails
constexpr int kRetreatSteps = 50;         // the held arm's way out of its pocket, at most
constexpr double kRetreatStep = 0.02;     // rad per step of it
constexpr double kRetreatReach = 0.07;    // m beyond the safety distance that it clears
constexpr double kStartSlack = 0.002;     // m the held arm's first edges may lose

// A tree of RRT-Connect: configurations and each one's parent (-1 for a root).
struct Tree {
  std::vector<Eigen::VectorXd> nodes;
  std::vector<int> parent;
  int nearest(const Eigen::VectorXd& q) const {
    int best = 0;
    double best_distance = INFINITY;
    for (int i = 0; i < static_cast<int>(nodes.size()); ++i) {
      const double d = (nodes[i] - q).squaredNorm();
      if (d < best_distance) {
        best_distance = d;
        best = i;
      }
    }
    return best;
  }
};

}  // namespace

void ArmDetourSettings::validate() const {
  const auto fail = [](const char* key, double value, const char* range) {
    std::ostringstream message;
    message << "arm_detour." << key << " is " << value << ", expected " << range;
    throw std::invalid_argument(message.str());
  };
  if (!(clearance >= 0.0 && std::isfinite(clearance))) fail("clearance", clearance, ">= 0");
  if (max_samples < 1) fail("max_samples", max_samples, ">= 1");
  if (!(step > 0.0 && std::isfinite(step))) fail("step", step, "> 0");
  if (shortcuts < 0) fail("shortcuts", shortcuts, ">= 0");
  if (!(speed_fraction > 0.0 && speed_fraction <= 1.0)) {
    fail("speed_fraction", speed_fraction, "in (0, 1]");
  }
  if (attempts < 1) fail("attempts", attempts, ">= 1");
}

ArmDetour::ArmDetour(const SerialChain& chain, const ArmDetourSettings& settings,
                     double safety_distance, const Eigen::Vector3d& tool_offset,
                     double joint_limit_margin)
    : chain_(chain),
      settings_(settings),
      safety_distance_(safety_distance),
      tool_offset_(tool_offset),
      margin_(joint_limit_margin),
      data_(chain),
      reach_(Eigen::VectorXd::Zero(chain.num_joints())) {
  settings_.validate();
  const int n = chain.num_joints();
  for (const LinkCapsule& c : chain.capsules()) {
    if (c.frame >= chain.joint_frame(0)) moving_.push_back(c);
  }
  // R_j: every joint j's origin o_j lies on its axis and is fixed in the links on both sides, so
  // the distances |o_{k+1} - o_k| and those of a capsule's ends to the last joint before it are
  // the same at every q (here q = 0). A point p beyond joint j moves at |p_dot| <= sum_j |q_dot_j|
  // |p - o_j|, and |p - o_j| <= sum_{k=j}^{m-1} |o_{k+1} - o_k| + |p - o_m|.
  forward_kinematics(chain, data_, Eigen::VectorXd::Zero(n));
  std::vector<Eigen::Vector3d> origin(n);
  for (int j = 0; j < n; ++j) origin[j] = frame_pose(data_, chain.joint_frame(j)).translation();
  for (const LinkCapsule& c : moving_) {
    int last = 0;
    for (int j = 0; j < n; ++j) {
      if (chain.joint_frame(j) <= c.frame) last = j;
    }
    const Eigen::Isometry3d& X = frame_pose(data_, c.frame);
    double lever = std::max((X * c.a - origin[last]).norm(), (X * c.b - origin[last]).norm());
    for (int j = last; j >= 0; --j) {
      reach_[j] = std::max(reach_[j], lever);
      if (j > 0) lever += (origin[j] - origin[j - 1]).norm();
    }
  }
}

void ArmDetour::use_obstacles(const std::vector<Obstacle>& obstacles) {
  shapes_.clear();
  for (const Obstacle& o : obstacles) shapes_.push_back(obstacle_shape(o));
}

double ArmDetour::clearance(const Eigen::VectorXd& q, const std::vector<Obstacle>& obstacles) {
  use_obstacles(obstacles);
  return clearance_at(q);
}

bool ArmDetour::edge_clear(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double floor,
                           const std::vector<Obstacle>& obstacles) {
  use_obstacles(obstacles);
  return edge_clear_at(a, b, floor);
}

double ArmDetour::clearance_at(const Eigen::VectorXd& q) {
  forward_kinematics(chain_, data_, q);
  double best = INFINITY;
  for (const LinkCapsule& c : moving_) {
    const Eigen::Isometry3d& X = frame_pose(data_, c.frame);
    const Eigen::Vector3d a = X * c.a;
    const Eigen::Vector3d b = X * c.b;
    for (const Shape& s : shapes_) {
      best = std::min(best, capsule_shape_contact(a, b, c.radius, s).distance);
    }
  }
  return best;
}

double ArmDetour::crowding(const Eigen::VectorXd& q, double reach) {
  forward_kinematics(chain_, data_, q);
  double sum = 0.0;
  for (const LinkCapsule& c : moving_) {
    const Eigen::Isometry3d& X = frame_pose(data_, c.frame);
    const Eigen::Vector3d a = X * c.a;
    const Eigen::Vector3d b = X * c.b;
    for (const Shape& s : shapes_) {
      const double gap = reach - capsule_shape_contact(a, b, c.radius, s).distance;
      if (gap > 0.0) sum += gap * gap;
    }
  }
  return sum;
}

bool ArmDetour::edge_clear_at(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double floor) {
  const double lipschitz = reach_.dot((b - a).cwiseAbs());
  double t = 0.0;
  for (;;) {
    const double c = clearance_at(a + t * (b - a));
    if (!(c >= floor)) return false;
    if (t >= 1.0 || lipschitz <= 0.0) return true;
    // No link comes nearer than `floor` for a further (c - floor) / lipschitz of the edge.
    const double dt = (c - floor) / lipschitz;
    if (dt < kMinEdgeStep) return false;
    t = std::min(1.0, t + dt);
  }
}

double ArmDetour::uniform(double lo, double hi) {
  // splitmix64 (Steele, Lea and Flood 2014): 53 random bits scaled into [lo, hi).
  std::uint64_t z = (random_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return lo + (hi - lo) * static_cast<double>(z >> 11) * 0x1.0p-53;
}

bool ArmDetour::within_margin(const Eigen::VectorXd& q) const {
  for (int i = 0; i < q.size(); ++i) {
    if (!(q[i] >= chain_.lower_limits()[i] + margin_ && q[i] <= chain_.upper_limits()[i] - margin_))
      return false;
  }
  return true;
}

// The goal pose's configurations that keep `floor`: inverse kinematics from the measured q and
// from random seeds, then each solution's self-motion walked both ways (steps of
// kSelfMotionStep along the Jacobian's null space, the pose restored by inverse kinematics), until
// a joint limit margin or 2 pi of arc. The quickest to reach from the measured q first.
std::vector<Eigen::VectorXd> ArmDetour::goal_configurations(const DetourRequest& request,
                                                            double floor) {
  const int n = chain_.num_joints();
  const int frame = chain_.tip_frame();
  const Eigen::Isometry3d goal = [&] {
    Eigen::Isometry3d X = request.goal;
    X.translation() = request.goal * tool_offset_;  // inverse_kinematics poses the point P
    return X;
  }();
  IkOptions solve;
  solve.tolerance_position = 1e-7;
  solve.tolerance_orientation = 1e-6;
  IkOptions restore = solve;
  restore.max_iterations = 30;
  std::vector<Eigen::VectorXd> found;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, n);
  for (int seed = 0; seed <= kIkSeeds; ++seed) {
    Eigen::VectorXd q = request.q;
    if (seed > 0) {
      for (int i = 0; i < n; ++i) {
        q[i] = uniform(chain_.lower_limits()[i] + margin_, chain_.upper_limits()[i] - margin_);
      }
    }
    const IkResult r = inverse_kinematics(chain_, data_, frame, tool_offset_, goal, solve, q);
    if (!r.converged || !within_margin(q)) continue;
    const Eigen::VectorXd solution = q;
    for (double side : {-1.0, 1.0}) {
      q = solution;
      Eigen::VectorXd previous = Eigen::VectorXd::Zero(n);
      for (int step = 0; step * kSelfMotionStep < kTwoPi; ++step) {
        if (clearance_at(q) >= floor) found.push_back(q);
        forward_kinematics(chain_, data_, q);
        frame_jacobian(chain_, data_, frame, tool_offset_, J);
        Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
        Eigen::VectorXd direction = svd.matrixV().col(n - 1);
        if (step == 0) direction *= side;
        if (step > 0 && direction.dot(previous) < 0.0) direction = -direction;
        previous = direction;
        q += kSelfMotionStep * direction;
        const IkResult k = inverse_kinematics(chain_, data_, frame, tool_offset_, goal, restore, q);
        if (!k.converged || !within_margin(q)) break;
      }
    }
  }
  // Nearest in time first: the time a joint-space move takes is set by its slowest joint.
  const auto duration = [&](const Eigen::VectorXd& x) {
    return (x - request.q).cwiseAbs().cwiseQuotient(chain_.velocity_limits()).maxCoeff();
  };
  std::sort(found.begin(), found.end(), [&](const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
    return duration(x) < duration(y);
  });
  return found;
}

DetourResult ArmDetour::plan(const DetourRequest& request) {
  DetourResult result;
  result.id = request.id;
  random_ = 0x5DEECE66Dull;          // the same request gives the same path
  use_obstacles(request.obstacles);  // the shapes once, for every distance below
  const int n = chain_.num_joints();
  // Every configuration and every edge keeps `floor`.
  const double floor = safety_distance_ + settings_.clearance;
  // The held arm sits at about the safety distance: its edges may start from what it has.
  const double start_clearance = clearance_at(request.q);
  const double start_floor = std::min(floor, start_clearance - kStartSlack);
  const std::vector<Eigen::VectorXd> goals = goal_configurations(request, floor);
  // The held arm's way out: steps of kRetreatStep down the gradient (central differences) of
  // the crowding sum_pairs max(0, safety_distance + kRetreatReach - d)^2, each step certified,
  // until no link is within kRetreatReach of the safety distance (or kRetreatSteps). The
  // configurations on the way are a branch of the start tree, so that the tree grows from free
  // space and not only from the pocket the arm was held in.
  std::vector<Eigen::VectorXd> retreat{request.q};
  {
    const double reach = safety_distance_ + kRetreatReach;
    Eigen::VectorXd q = request.q;
    Eigen::VectorXd gradient(n);
    double from_floor = start_floor;
    for (int step = 0; step < kRetreatSteps && crowding(q, reach) > 0.0; ++step) {
      for (int i = 0; i < n; ++i) {
        Eigen::VectorXd plus = q, minus = q;
        plus[i] += 1e-6;
        minus[i] -= 1e-6;
        gradient[i] = (crowding(plus, reach) - crowding(minus, reach)) / 2e-6;
      }
      if (!(gradient.norm() > 0.0)) break;
      Eigen::VectorXd next = q - kRetreatStep * gradient.normalized();
      for (int i = 0; i < n; ++i) {
        next[i] = std::clamp(next[i], chain_.lower_limits()[i] + margin_,
                             chain_.upper_limits()[i] - margin_);
      }
      if (!edge_clear_at(q, next, from_floor)) break;
      from_floor = std::min(floor, clearance_at(next) - kStartSlack);
      q = next;
      retreat.push_back(q);
    }
  }
  result.goal_configurations = static_cast<int>(goals.size());
  if (goals.empty()) {
    result.reason = "no configuration of the goal pose keeps the clearance";
    return result;
  }
  const auto finish = [&](std::vector<Eigen::VectorXd> path) {
    // Random shortcuts: a straight edge between two configurations of the path replaces what
    // lies between them when it is certified.
    for (int k = 0; k < settings_.shortcuts && path.size() > 2; ++k) {
      const int size = static_cast<int>(path.size());
      int i = static_cast<int>(uniform(0.0, size - 2.0));
      int j = static_cast<int>(uniform(i + 2.0, size));
      i = std::clamp(i, 0, size - 3);
      j = std::clamp(j, i + 2, size - 1);
      if (edge_clear_at(path[i], path[j], i == 0 ? start_floor : floor)) {
        path.erase(path.begin() + i + 1, path.begin() + j);
      }
    }
    result.clearance = INFINITY;
    for (std::size_t i = 1; i < path.size(); ++i) {
      result.clearance = std::min(result.clearance, clearance_at(path[i]));
    }
    result.path = std::move(path);
    result.found = true;
    return result;
  };
  // A straight edge to one of the nearest goal configurations first.
  for (int k = 0; k < std::min<int>(kDirectTries, goals.size()); ++k) {
    if (edge_clear_at(request.q, goals[k], start_floor)) {
      return finish({request.q, goals[k]});
    }
  }
  // RRT-Connect (Kuffner and LaValle 2000): a tree from the measured q, one rooted at every goal
  // configuration; each iteration extends one tree toward a random configuration and the other
  // greedily toward the new node, then they swap.
  Tree start_tree;
  for (std::size_t k = 0; k < retreat.size(); ++k) {
    start_tree.nodes.push_back(retreat[k]);
    start_tree.parent.push_back(static_cast<int>(k) - 1);
  }
  Tree goal_tree;
  for (const Eigen::VectorXd& g : goals) {
    goal_tree.nodes.push_back(g);
    goal_tree.parent.push_back(-1);
  }
  // Grows `tree` from its node nearest to `target` by at most settings_.step; the new node's
  // index, or -1 when the edge or the node is not clear. *reached: the new node is the target.
  const auto extend = [&](Tree& tree, bool from_start, const Eigen::VectorXd& target,
                          bool* reached) {
    const int near = tree.nearest(target);
    const Eigen::VectorXd& from = tree.nodes[near];
    const double distance = (target - from).norm();
    *reached = distance <= settings_.step;
    const Eigen::VectorXd to =
        *reached ? target : Eigen::VectorXd(from + (settings_.step / distance) * (target - from));
    if (clearance_at(to) < floor) return -1;
    if (!edge_clear_at(from, to, from_start && near == 0 ? start_floor : floor)) {
      return -1;
    }
    tree.nodes.push_back(to);
    tree.parent.push_back(near);
    return static_cast<int>(tree.nodes.size()) - 1;
  };
  Tree* a = &start_tree;
  Tree* b = &goal_tree;
  Eigen::VectorXd sample(n);
  for (int iteration = 0; iteration < settings_.max_samples; ++iteration) {
    result.samples = iteration + 1;
    for (int i = 0; i < n; ++i) {
      sample[i] = uniform(chain_.lower_limits()[i] + margin_, chain_.upper_limits()[i] - margin_);
    }
    bool reached = false;
    const int added = extend(*a, a == &start_tree, sample, &reached);
    if (added >= 0) {
      const Eigen::VectorXd target = a->nodes[added];
      int last = -1;
      bool joined = false;
      for (;;) {
        const int grown = extend(*b, b == &start_tree, target, &reached);
        if (grown < 0) break;
        last = grown;
        joined = reached;
        if (reached) break;
      }
      if (joined) {
        // The two trees meet at `target`: the start tree's branch from its root to it, then the
        // goal tree's from it toward its root (a goal configuration).
        const int start_end = a == &start_tree ? added : last;
        const int goal_end = a == &start_tree ? last : added;
        std::vector<Eigen::VectorXd> path;
        for (int k = start_end; k >= 0; k = start_tree.parent[k]) {
          path.push_back(start_tree.nodes[k]);
        }
        std::reverse(path.begin(), path.end());
        for (int k = goal_tree.parent[goal_end]; k >= 0; k = goal_tree.parent[k]) {
          path.push_back(goal_tree.nodes[k]);
        }
        return finish(std::move(path));
      }
    }
    std::swap(a, b);
  }
  std::ostringstream reason;
  reason << "no path in " << settings_.max_samples << " samples (" << goals.size()
         << " goal configurations)";
  result.reason = reason.str();
  return result;
}

}  // namespace dmpfield
