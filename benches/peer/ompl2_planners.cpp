// OMPL 2.0 peers for issue #21 item 7: TRRT, TRRTstar, ATRRT, AORRTC and BIT* plan the carrying pair on
// dualcarry's problem under dualcarry's refinement objective J = length + lambda * integral of c dsigma.
//
// Build against an OMPL 2.0 source build (benches/peer/build_ompl.sh makes one):
//   g++ -O2 -std=c++17 benches/peer/ompl2_planners.cpp -I SRC/src -I BUILD/src -I /usr/include/eigen3 \
//       -L BUILD/lib -Wl,-rpath,BUILD/lib -lompl -o ompl2_planners
// Run (benches/peer/ompl2_compare.py writes the problem file from a dualcarry map and runs this):
//   ompl2_planners PROBLEM --planner NAME --seed S [--runs N] [--time-limit s] [--resolution m] [--weight w]
//   ompl2_planners PROBLEM --verdicts < configs.txt   (one "x1 y1 x2 y2" a line in, a 0/1 verdict a line out)
//
// PROBLEM, a plain text file, one record a line (numbers separated by spaces):
//   formation IDEAL MIN MAX UAV_RADIUS OBJECT_WIDTH
//   start X1 Y1 X2 Y2
//   goal X1 Y1 X2 Y2
//   border N X Y X Y ...        (a simple polygon, concave allowed)
//   obstacle N X Y X Y ...      (any number of simple polygons)
//
// Configuration space: RealVectorStateSpace(4) = (x1, y1, x2, y2), each UAV bounded by the border's bounding box.
// Feasibility (SPEC section 1, docs/reference.md "The map file"): min <= d <= max, both UAV discs and the object
// rectangle (between the UAV centres, OBJECT_WIDTH wide) inside the border and touching no obstacle; touching
// counts as a collision. Written here for polygons: a disc is inside a polygon's complement/interior by its
// centre's side and its distance to every edge; the rectangle by edge-against-edge tests and one point's side.
// Motions: OMPL's DiscreteMotionValidator, states at most `resolution` (default 0.01 m, 4-D) apart.
//
// Objective (PairObjective): dualcarry's `refine::objective` on straight 4-D edges (rust/planning/quality.rs):
//   motionCost(a, b) = L(a, b) + w * integral over the edge of c(d) dsigma,
//   L(a, b) = (|dp1| + |dp2|) / 2 (the mean of the UAVs' displacements), dsigma = L d(lambda),
//   c(d) = ((d - l) * 10)^4 (eq. 6.1, dualcarry's default cost), w = --weight (default 1, dualcarry's
//   integrated_cost_weight); the integral by 8-point Gauss-Legendre on pieces of at most 0.5 m change of the
//   UAV1 -> UAV2 vector. stateCost(q) = c(d(q)) (the TRRT family's transition tests read it). Admissible
//   heuristics: motionCostHeuristic = L, cost-to-go = L to the goal state (c >= 0; L is a metric).
//
// Each run is a forked child that calls ompl::RNG::setSeed(seed) first. One JSON line per run on stdout:
//   {"planner", "seed", "time_limit", "exact", "solve_time", "first_solution_time", "progress": [[t, J], ...],
//    "path": [[x1, y1, x2, y2], ...]}
// Only exact solutions that join the start to the goal count (best_exact), the least J of them.
// first_solution_time (s since solve began, null if none): for the one-tree planners (TRRT, TRRTstar, ATRRT)
// the first time a tree node satisfies the goal (ATRRT hands its path to the problem definition only when it
// stops); for AORRTC and BIT* (two trees / a graph grown from both ends) the first time the problem definition
// holds an exact solution, polled at every termination-condition check. progress: each new best exact solution
// held by the problem definition, as OMPL's benchmark "best cost" progress.

#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/AORRTC.h>
#include <ompl/geometric/planners/rrt/ATRRT.h>
#include <ompl/geometric/planners/rrt/TRRT.h>
#include <ompl/geometric/planners/rrt/TRRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <ompl/util/Time.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "peer_common.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

struct Pt
{
    double x, y;
};
using Poly = std::vector<Pt>;
using Q = std::array<double, 4>;

struct Problem
{
    double ideal = 0, dmin = 0, dmax = 0, radius = 0, width = 0;
    Q start{}, goal{};
    Poly border;
    std::vector<Poly> obstacles;
};

static Problem read_problem(const std::string &path)
{
    std::ifstream in(path);
    if (!in)
        throw std::runtime_error(path + ": cannot open");
    Problem p;
    std::string line;
    int have = 0;
    int lineno = 0;
    while (std::getline(in, line))
    {
        ++lineno;
        std::istringstream ss(line);
        std::string key;
        if (!(ss >> key))
            continue;
        const std::string where = path + ":" + std::to_string(lineno) + ": " + key;
        auto polygon = [&]() {
            std::size_t n = 0;
            if (!(ss >> n) || n < 3)
                throw std::runtime_error(where + ": expected a vertex count >= 3");
            Poly poly(n);
            for (auto &v : poly)
                if (!(ss >> v.x >> v.y))
                    throw std::runtime_error(where + ": expected " + std::to_string(n) + " vertices");
            return poly;
        };
        if (key == "formation")
        {
            if (!(ss >> p.ideal >> p.dmin >> p.dmax >> p.radius >> p.width))
                throw std::runtime_error(where + ": expected 5 numbers");
            have |= 1;
        }
        else if (key == "start" || key == "goal")
        {
            Q &q = key == "start" ? p.start : p.goal;
            if (!(ss >> q[0] >> q[1] >> q[2] >> q[3]))
                throw std::runtime_error(where + ": expected 4 numbers");
            have |= key == "start" ? 2 : 4;
        }
        else if (key == "border")
        {
            p.border = polygon();
            have |= 8;
        }
        else if (key == "obstacle")
            p.obstacles.push_back(polygon());
        else
            throw std::runtime_error(where + ": unknown record");
    }
    if (have != 15)
        throw std::runtime_error(path + ": formation, start, goal and border are required");
    return p;
}

// ---- geometry ----

static double orient(const Pt &a, const Pt &b, const Pt &c)
{
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Closed segments ab and cd share a point (crossing, touching or overlapping).
static bool segments_touch(const Pt &a, const Pt &b, const Pt &c, const Pt &d)
{
    const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
    if (o1 == 0 && o2 == 0)
        return std::max(std::min(a.x, b.x), std::min(c.x, d.x)) <= std::min(std::max(a.x, b.x), std::max(c.x, d.x)) &&
               std::max(std::min(a.y, b.y), std::min(c.y, d.y)) <= std::min(std::max(a.y, b.y), std::max(c.y, d.y));
    return ((o1 <= 0 && o2 >= 0) || (o1 >= 0 && o2 <= 0)) && ((o3 <= 0 && o4 >= 0) || (o3 >= 0 && o4 <= 0));
}

static double segment_distance2(const Pt &p, const Pt &a, const Pt &b)
{
    const double ux = b.x - a.x, uy = b.y - a.y;
    const double len2 = ux * ux + uy * uy;
    double t = len2 > 0 ? ((p.x - a.x) * ux + (p.y - a.y) * uy) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    const double ex = p.x - (a.x + t * ux), ey = p.y - (a.y + t * uy);
    return ex * ex + ey * ey;
}

// Even-odd rule; a point on an edge may go either way (callers exclude those by a distance or an edge test).
static bool point_in_polygon(const Poly &poly, const Pt &p)
{
    bool in = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    {
        const Pt &a = poly[i], &b = poly[j];
        if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x)
            in = !in;
    }
    return in;
}

static double polygon_distance2(const Poly &poly, const Pt &p)
{
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
        best = std::min(best, segment_distance2(p, poly[j], poly[i]));
    return best;
}

static bool polygon_edges_touch(const Poly &poly, const std::array<Pt, 4> &rect)
{
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
        for (int k = 0; k < 4; ++k)
            if (segments_touch(poly[j], poly[i], rect[k], rect[(k + 1) % 4]))
                return true;
    return false;
}

// p strictly inside the convex rectangle (corners in order).
static bool in_rectangle(const std::array<Pt, 4> &r, const Pt &p)
{
    bool pos = false, neg = false;
    for (int k = 0; k < 4; ++k)
    {
        const double o = orient(r[k], r[(k + 1) % 4], p);
        pos = pos || o >= 0;
        neg = neg || o <= 0;
    }
    return !(pos && neg);
}

class PairChecker : public ob::StateValidityChecker
{
public:
    PairChecker(const ob::SpaceInformationPtr &si, const Problem &p) : ob::StateValidityChecker(si), p_(p)
    {
    }

    bool isValid(const ob::State *state) const override
    {
        const double *q = state->as<ob::RealVectorStateSpace::StateType>()->values;
        return feasible(q[0], q[1], q[2], q[3]);
    }

    bool feasible(double x1, double y1, double x2, double y2) const
    {
        const double dx = x2 - x1, dy = y2 - y1;
        const double d = std::sqrt(dx * dx + dy * dy);
        if (!(d >= p_.dmin && d <= p_.dmax))
            return false;
        const double r2 = p_.radius * p_.radius;
        for (const Pt c : {Pt{x1, y1}, Pt{x2, y2}})
        {
            if (!point_in_polygon(p_.border, c) || polygon_distance2(p_.border, c) <= r2)
                return false;
            for (const Poly &o : p_.obstacles)
                if (point_in_polygon(o, c) || polygon_distance2(o, c) <= r2)
                    return false;
        }
        const double h = 0.5 * p_.width;
        const double nx = -dy / d * h, ny = dx / d * h;
        const std::array<Pt, 4> rect{{{x1 + nx, y1 + ny}, {x2 + nx, y2 + ny}, {x2 - nx, y2 - ny}, {x1 - nx, y1 - ny}}};
        if (polygon_edges_touch(p_.border, rect) || !point_in_polygon(p_.border, rect[0]))
            return false;
        for (const Poly &o : p_.obstacles)
            if (polygon_edges_touch(o, rect) || point_in_polygon(o, rect[0]) || in_rectangle(rect, o[0]))
                return false;
        return true;
    }

private:
    const Problem &p_;
};

// ---- the objective ----

using peer::distance_cost;

static double edge_length(const double *a, const double *b)
{
    return 0.5 * (std::hypot(b[0] - a[0], b[1] - a[1]) + std::hypot(b[2] - a[2], b[3] - a[3]));
}

// Gauss-Legendre, 8 points on [0, 1] (nodes (1 + x_i) / 2 and weights w_i / 2 of the [-1, 1] rule).
static const std::array<double, 8> GL_X = {0.0198550717512318, 0.1016667612931866, 0.2372337950418355,
                                           0.4082826787521751, 0.5917173212478249, 0.7627662049581645,
                                           0.8983332387068134, 0.9801449282487682};
static const std::array<double, 8> GL_W = {0.0506142681451881, 0.1111905172266872, 0.1568533229389436,
                                           0.1813418916891810, 0.1813418916891810, 0.1568533229389436,
                                           0.1111905172266872, 0.0506142681451881};

static double edge_cost_integral(const double *a, const double *b, double ideal)
{
    const double sigma = edge_length(a, b);
    if (sigma == 0.0)
        return 0.0;
    const double r0x = a[2] - a[0], r0y = a[3] - a[1];
    const double drx = (b[2] - b[0]) - r0x, dry = (b[3] - b[1]) - r0y;
    const int pieces = std::clamp(static_cast<int>(std::ceil(std::hypot(drx, dry) / 0.5)), 1, 256);
    double sum = 0.0;
    for (int k = 0; k < pieces; ++k)
        for (int i = 0; i < 8; ++i)
        {
            const double t = (k + GL_X[i]) / pieces;
            sum += GL_W[i] * distance_cost(std::hypot(r0x + t * drx, r0y + t * dry), ideal);
        }
    return sum / pieces * sigma;
}

class PairObjective : public ob::OptimizationObjective
{
public:
    PairObjective(const ob::SpaceInformationPtr &si, double ideal, double weight, Q goal)
      : ob::OptimizationObjective(si), ideal_(ideal), weight_(weight), goal_(goal)
    {
        description_ = "dualcarry J = length + w * integral of c dsigma";
        setCostThreshold(ob::Cost(0.0));  // never satisfied: every planner runs to its time limit
        setCostToGoHeuristic([this](const ob::State *s, const ob::Goal *) {
            return ob::Cost(edge_length(values(s), goal_.data()));
        });
    }

    ob::Cost stateCost(const ob::State *s) const override
    {
        const double *q = values(s);
        return ob::Cost(distance_cost(std::hypot(q[2] - q[0], q[3] - q[1]), ideal_));
    }

    ob::Cost motionCost(const ob::State *s1, const ob::State *s2) const override
    {
        const double *a = values(s1), *b = values(s2);
        return ob::Cost(edge_length(a, b) + weight_ * edge_cost_integral(a, b, ideal_));
    }

    ob::Cost motionCostHeuristic(const ob::State *s1, const ob::State *s2) const override
    {
        return ob::Cost(edge_length(values(s1), values(s2)));
    }

private:
    static const double *values(const ob::State *s)
    {
        return s->as<ob::RealVectorStateSpace::StateType>()->values;
    }
    double ideal_, weight_;
    Q goal_;
};

// The goal state, remembering when a state first satisfied it (the one-tree planners' first solution).
class TimedGoal : public ob::GoalState
{
public:
    TimedGoal(const ob::SpaceInformationPtr &si) : ob::GoalState(si)
    {
    }

    bool isSatisfied(const ob::State *st, double *distance) const override
    {
        const bool ok = ob::GoalState::isSatisfied(st, distance);
        if (ok && !first_ && armed_)
            first_ = ompl::time::now();
        return ok;
    }

    bool isSatisfied(const ob::State *st) const override
    {
        return isSatisfied(st, nullptr);
    }

    void arm()
    {
        armed_ = true;
    }

    mutable std::optional<ompl::time::point> first_;

private:
    bool armed_ = false;
};

// ---- one run ----

// The exact solution of least J among those the problem definition holds (its own order goes by the cost each
// planner reports, which AORRTC gives as the state space's path length), or null.
// A solution counts only when it joins the start to the goal: AORRTC of 2.0.2 also hands over a path of two goal
// states, and ATRRT its path goal first (reversed here).
static std::shared_ptr<og::PathGeometric> best_exact(const ob::ProblemDefinition &pdef,
                                                     const ob::OptimizationObjective &objective,
                                                     int *restored = nullptr)
{
    const auto si = pdef.getSpaceInformation();
    const ob::State *start = pdef.getStartState(0);
    const ob::State *goal = pdef.getGoal()->as<ob::GoalState>()->getState();
    std::shared_ptr<og::PathGeometric> best;
    double best_cost = std::numeric_limits<double>::infinity();
    const ob::OptimizationObjectivePtr opt(const_cast<ob::OptimizationObjective *>(&objective),
                                           [](ob::OptimizationObjective *) {});
    for (const auto &s : pdef.getSolutions())
        if (!s.approximate_)
        {
            auto given = std::dynamic_pointer_cast<og::PathGeometric>(s.path_);
            if (!given || given->getStateCount() < 2)
                continue;
            auto path = std::make_shared<og::PathGeometric>(*given);
            const std::size_t last = path->getStateCount() - 1;
            if (si->equalStates(path->getState(0), goal) && si->equalStates(path->getState(last), start))
                path->reverse();
            // AORRTC of 2.0.2 hands over its paths with the first state (its start tree's root) overwritten by the
            // goal state; its second state is the start tree's first child. The start is put back (counted in
            // "start_restored"); the restored first edge is checked like every other by the exact motion check.
            if (last >= 2 && si->equalStates(path->getState(0), goal) && si->equalStates(path->getState(last), goal) &&
                !si->equalStates(path->getState(1), goal))
            {
                si->copyState(path->getState(0), start);
                if (restored)
                    ++*restored;
            }
            if (!si->equalStates(path->getState(0), start) || !si->equalStates(path->getState(last), goal))
                continue;
            const double c = path->cost(opt).value();
            if (c < best_cost)
                best_cost = c, best = path;
        }
    return best;
}

struct Options
{
    std::string problem, planner;
    unsigned long seed = 1;
    int runs = 1;
    double time_limit = 10.0, resolution = 0.01, weight = 1.0;
    bool verdicts = false;
};

static ob::PlannerPtr make_planner(const std::string &name, const ob::SpaceInformationPtr &si, bool &one_tree)
{
    one_tree = true;
    if (name == "TRRT")
        return std::make_shared<og::TRRT>(si);
    if (name == "TRRTstar")
        return std::make_shared<og::TRRTstar>(si);
    if (name == "ATRRT")
        return std::make_shared<og::ATRRT>(si);
    one_tree = false;
    if (name == "AORRTC")
        return std::make_shared<og::AORRTC>(si);
    if (name == "BITstar")
        return std::make_shared<og::BITstar>(si);
    throw std::runtime_error("unknown planner " + name + " (TRRT, TRRTstar, ATRRT, AORRTC, BITstar)");
}

static std::string json_path(const og::PathGeometric &path)
{
    std::ostringstream out;
    out.precision(17);
    out << "[";
    for (std::size_t i = 0; i < path.getStateCount(); ++i)
    {
        const double *v = path.getState(i)->as<ob::RealVectorStateSpace::StateType>()->values;
        out << (i ? ", " : "") << "[" << v[0] << ", " << v[1] << ", " << v[2] << ", " << v[3] << "]";
    }
    out << "]";
    return out.str();
}

static void run_one(const Problem &p, const Options &o, unsigned long seed)
{
    ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed));
    auto space = std::make_shared<ob::RealVectorStateSpace>(4);
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const Pt &v : p.border)
        x0 = std::min(x0, v.x), x1 = std::max(x1, v.x), y0 = std::min(y0, v.y), y1 = std::max(y1, v.y);
    ob::RealVectorBounds bounds(4);
    for (int i : {0, 2})
        bounds.setLow(i, x0), bounds.setHigh(i, x1), bounds.setLow(i + 1, y0), bounds.setHigh(i + 1, y1);
    space->setBounds(bounds);
    space->setLongestValidSegmentFraction(o.resolution / space->getMaximumExtent());

    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(std::make_shared<PairChecker>(si, p));
    si->setMotionValidator(std::make_shared<ob::DiscreteMotionValidator>(si));
    si->setup();

    ob::ScopedState<ob::RealVectorStateSpace> start(space), goal_state(space);
    for (int i = 0; i < 4; ++i)
        start[i] = p.start[i], goal_state[i] = p.goal[i];
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->addStartState(start);
    auto goal = std::make_shared<TimedGoal>(si);
    goal->setState(goal_state);
    pdef->setGoal(goal);
    auto objective = std::make_shared<PairObjective>(si, p.ideal, o.weight, p.goal);
    pdef->setOptimizationObjective(objective);

    bool one_tree = true;
    ob::PlannerPtr planner = make_planner(o.planner, si, one_tree);
    planner->setProblemDefinition(pdef);
    planner->setup();  // outside the timing, as for the OMPL 1.5 peer

    std::vector<std::array<double, 2>> progress;
    std::optional<double> first_published;
    std::size_t seen = 0;
    int restored = 0;
    std::shared_ptr<og::PathGeometric> kept;
    goal->arm();
    const auto t0 = ompl::time::now();
    const auto deadline = t0 + ompl::time::seconds(o.time_limit);
    auto poll = [&]() {
        const std::size_t n = pdef->getSolutionCount();
        if (n != seen)
        {
            seen = n;
            const double t = ompl::time::seconds(ompl::time::now() - t0);
            if (const auto best = best_exact(*pdef, *objective, &restored))
            {
                if (!first_published)
                    first_published = t;
                const double c = best->cost(objective).value();  // J of the path itself
                if (progress.empty() || c < progress.back()[1])
                {
                    progress.push_back({t, c});
                    kept = best;  // a copy: AORRTC simplifies the paths it handed over in place afterwards
                }
            }
        }
    };
    const ob::PlannerTerminationCondition ptc([&]() {
        poll();
        return ompl::time::now() >= deadline;
    });
    const ob::PlannerStatus status = planner->solve(ptc);
    const double elapsed = ompl::time::seconds(ompl::time::now() - t0);
    poll();
    // Any exact solution the planner handed to the problem definition counts, whatever status solve() returned
    // (AORRTC of 2.0.2 returns INVALID_GOAL, "Zero-length path found", after its first improvement).
    auto best = best_exact(*pdef, *objective, &restored);
    if (kept && (!best || kept->cost(objective).value() < best->cost(objective).value()))
        best = kept;
    const bool exact = best != nullptr;

    std::optional<double> first;
    if (one_tree && goal->first_)
        first = ompl::time::seconds(*goal->first_ - t0);
    else if (!one_tree)
        first = first_published;
    if (first && !exact)
        first.reset();  // a goal touch the planner never turned into a solution does not count

    std::ostringstream out;
    out.precision(17);
    out << "{\"planner\": \"" << o.planner << "\", \"seed\": " << seed << ", \"time_limit\": " << o.time_limit
        << ", \"resolution\": " << o.resolution << ", \"weight\": " << o.weight
        << ", \"exact\": " << (exact ? "true" : "false") << ", \"status\": \"" << status.asString() << "\""
        << ", \"start_restored\": " << restored << ", \"solve_time\": " << elapsed
        << ", \"first_solution_time\": ";
    if (first)
        out << *first;
    else
        out << "null";
    out << ", \"progress\": [";
    for (std::size_t i = 0; i < progress.size(); ++i)
        out << (i ? ", " : "") << "[" << progress[i][0] << ", " << progress[i][1] << "]";
    out << "]";
    if (exact)
        out << ", \"ompl_cost\": " << best->cost(objective).value() << ", \"path\": " << json_path(*best);
    out << "}";
    std::cout << out.str() << std::endl;
}

int main(int argc, char **argv)
{
    Options o;
    try
    {
        for (int i = 1; i < argc; ++i)
        {
            std::string a = argv[i];
            auto value = [&]() -> std::string {
                if (i + 1 >= argc)
                    throw std::runtime_error(a + " needs a value");
                return argv[++i];
            };
            if (a == "--planner")
                o.planner = value();
            else if (a == "--seed")
                o.seed = std::stoul(value());
            else if (a == "--runs")
                o.runs = std::stoi(value());
            else if (a == "--time-limit")
                o.time_limit = std::stod(value());
            else if (a == "--resolution")
                o.resolution = std::stod(value());
            else if (a == "--weight")
                o.weight = std::stod(value());
            else if (a == "--verdicts")
                o.verdicts = true;
            else if (a.rfind("--", 0) == 0)
                throw std::runtime_error("unknown option " + a);
            else
                o.problem = a;
        }
        if (o.problem.empty() || o.runs < 1 || o.resolution <= 0 || o.time_limit <= 0 ||
            (!o.verdicts && o.planner.empty()))
            throw std::runtime_error("usage: ompl2_planners PROBLEM --planner NAME [--seed S] [--runs N] "
                                     "[--time-limit s] [--resolution m] [--weight w] | PROBLEM --verdicts");
        const Problem p = read_problem(o.problem);
        ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
        if (o.verdicts)
        {
            auto space = std::make_shared<ob::RealVectorStateSpace>(4);
            space->setBounds(-1e6, 1e6);
            PairChecker checker(std::make_shared<ob::SpaceInformation>(space), p);
            return peer::print_verdicts(checker);
        }
        const std::vector<std::string> known = {"TRRT", "TRRTstar", "ATRRT", "AORRTC", "BITstar"};
        if (std::find(known.begin(), known.end(), o.planner) == known.end())
            throw std::runtime_error("unknown planner " + o.planner + " (TRRT, TRRTstar, ATRRT, AORRTC, BITstar)");
        peer::run_each_seed_forked(o.runs, o.seed, [&](unsigned long seed) { run_one(p, o, seed); });
    }
    catch (const std::exception &e)
    {
        std::cerr << "ompl2_planners: " << e.what() << "\n";
        return 2;
    }
    return 0;
}
