// OMPL peer for issue #4: OMPL's C++ TRRT plans the carrying pair with the thesis's cost.
//
// Build (Debian 12, libompl-dev 1.5):
//   g++ -O2 -o ompl_trrt benches/peer/ompl_trrt.cpp $(pkg-config --cflags --libs ompl)
// Run:
//   ./ompl_trrt benches/peer/gap-1m.yaml --seed 1 --runs 50 [--time-limit 30] [--range R]
//              [--resolution 0.01]
//   ./ompl_trrt benches/peer/gap-1m.yaml --verdicts < configs.txt
//     (one "x1 y1 x2 y2" a line in, one 0/1 feasibility verdict a line out: compare.py checks with it that
//      this checker and dualcarry's collision world agree)
// benches/peer/compare.py builds and runs it; see docs/planning.md, "OMPL peer".
//
// Configuration space: RealVectorStateSpace(4) = (x1, y1, x2, y2), each UAV bounded by the border's bounding box.
// Feasibility is SPEC §1's for this map class: the border is an axis-aligned rectangle and every obstacle an
// axis-aligned rectangle (the reader refuses anything else). Feasible when min_distance <= d <= max_distance,
// both UAV discs (uav_radius) and the object rectangle (length d between the centres, object_width wide) lie
// strictly inside the border and touch no obstacle (touching counts as a collision, as in rust/world.rs).
// Motions: OMPL's DiscreteMotionValidator, which checks states spaced at most `resolution` (default 0.01 m,
// 4-D Euclidean) apart along the straight segment; the longest valid segment fraction is resolution / the
// space's maximum extent.
// State cost: eq. 6.1, c(q) = ((d - l) * 10)^4; TRRT's transition test uses it.
//
// Each run is a forked child process that calls ompl::RNG::setSeed(seed) before any RNG exists, so run i is
// seed + i exactly, whatever ran before it. One JSON line per run on stdout:
//   {"seed", "success", "time" (s, TRRT::solve alone, one thread), "path_nodes", "path_cost_resampled",
//    "path_cost_nodes", "path": [[x1, y1, x2, y2], ...]}
// path_cost_resampled: every path edge is cut into ceil(max(|dp1|, |dp2|) / 0.25) equal pieces (the UAV with
// the longer way moves at most 0.25 m per piece, dualcarry's step), and eq. 6.1 is summed over all the
// resulting states, each shared vertex once, start and goal included. path_cost_nodes: the sum over the
// path's own states (Table 6.1's definition, which depends on the planner's step).

#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/TRRT.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <ompl/util/Time.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "peer_common.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

struct Rect
{
    double x0, y0, x1, y1;
};

struct MapSpec
{
    Rect border{};
    std::vector<Rect> walls;
    double ideal = 0, dmin = 0, dmax = 0, radius = 0, width = 0;
    double sx = 0, sy = 0, syaw = 0, gx = 0, gy = 0, gyaw = 0;
};

// ---- a tiny reader for the one YAML shape of benches/peer/*.yaml (flow lists, one key per line) ----

static std::vector<double> numbers(const std::string &s)
{
    std::vector<double> out;
    std::string cur;
    for (char c : s)
    {
        if ((c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E')
            cur += c;
        else
        {
            if (!cur.empty())
                out.push_back(std::stod(cur));
            cur.clear();
        }
    }
    if (!cur.empty())
        out.push_back(std::stod(cur));
    return out;
}

static Rect rect_of(const std::vector<double> &v, const std::string &what)
{
    if (v.size() != 8)
        throw std::runtime_error(what + ": expected a rectangle of 4 points");
    Rect r{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
           -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (int i = 0; i < 4; ++i)
    {
        r.x0 = std::min(r.x0, v[2 * i]);
        r.x1 = std::max(r.x1, v[2 * i]);
        r.y0 = std::min(r.y0, v[2 * i + 1]);
        r.y1 = std::max(r.y1, v[2 * i + 1]);
    }
    // axis-aligned: every vertex must be a corner of the bounding box
    for (int i = 0; i < 4; ++i)
    {
        bool xs = v[2 * i] == r.x0 || v[2 * i] == r.x1;
        bool ys = v[2 * i + 1] == r.y0 || v[2 * i + 1] == r.y1;
        if (!xs || !ys)
            throw std::runtime_error(what + ": only axis-aligned rectangles are supported");
    }
    return r;
}

static MapSpec read_map(const std::string &path)
{
    std::ifstream in(path);
    if (!in)
        throw std::runtime_error(path + ": cannot open");
    MapSpec m;
    std::string line;
    bool have_border = false;
    int found = 0;
    while (std::getline(in, line))
    {
        auto hash = line.find('#');
        if (hash != std::string::npos && line.find('"') == std::string::npos)
            line = line.substr(0, hash);
        auto colon = line.find(':');
        if (colon == std::string::npos)
            continue;
        std::string key = line.substr(0, colon);
        key.erase(0, key.find_first_not_of(" -"));
        key.erase(key.find_last_not_of(' ') + 1);
        std::string rest = line.substr(colon + 1);
        auto num1 = [&](double &dst) {
            auto v = numbers(rest);
            if (v.size() != 1)
                throw std::runtime_error(path + ": " + key + ": expected one number");
            dst = v[0];
            ++found;
        };
        if (key == "border")
        {
            m.border = rect_of(numbers(rest), path + ": border");
            have_border = true;
        }
        else if (key == "polygon")
            m.walls.push_back(rect_of(numbers(rest), path + ": obstacle"));
        else if (key == "circle")
            throw std::runtime_error(path + ": circles are not supported by this peer");
        else if (key == "ideal_distance")
            num1(m.ideal);
        else if (key == "min_distance")
            num1(m.dmin);
        else if (key == "max_distance")
            num1(m.dmax);
        else if (key == "uav_radius")
            num1(m.radius);
        else if (key == "object_width")
            num1(m.width);
        else if (key == "start" || key == "goal")
        {
            // {x: X, y: Y, yaw_deg: A}: strip the key names, keep the numbers
            std::string body = rest;
            for (const char *k : {"yaw_deg", "x", "y"})
            {
                std::string kk(k);
                for (auto p = body.find(kk + ":"); p != std::string::npos; p = body.find(kk + ":"))
                    body.replace(p, kk.size() + 1, " ");
            }
            auto v = numbers(body);
            if (v.size() != 3)
                throw std::runtime_error(path + ": " + key + ": expected {x, y, yaw_deg}");
            if (key == "start")
                m.sx = v[0], m.sy = v[1], m.syaw = v[2] * M_PI / 180.0;
            else
                m.gx = v[0], m.gy = v[1], m.gyaw = v[2] * M_PI / 180.0;
            ++found;
        }
    }
    if (!have_border || found != 7)
        throw std::runtime_error(path + ": border, formation (5 values), start and goal are required");
    return m;
}

// ---- SPEC §1 feasibility for axis-aligned rectangles ----

class PairChecker : public ob::StateValidityChecker
{
public:
    PairChecker(const ob::SpaceInformationPtr &si, MapSpec m) : ob::StateValidityChecker(si), m_(std::move(m))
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
        if (!(d >= m_.dmin && d <= m_.dmax))
            return false;
        const double r = m_.radius;
        const Rect &b = m_.border;
        // discs strictly inside the border (touching its edge is a collision)
        for (auto p : {std::array<double, 2>{x1, y1}, std::array<double, 2>{x2, y2}})
            if (!(p[0] - r > b.x0 && p[0] + r < b.x1 && p[1] - r > b.y0 && p[1] + r < b.y1))
                return false;
        // object rectangle corners strictly inside the (convex) border
        const double ux = dx / d, uy = dy / d, h = 0.5 * m_.width;
        const double nx = -uy * h, ny = ux * h;
        const std::array<std::array<double, 2>, 4> corners{{{x1 + nx, y1 + ny},
                                                             {x2 + nx, y2 + ny},
                                                             {x2 - nx, y2 - ny},
                                                             {x1 - nx, y1 - ny}}};
        for (const auto &c : corners)
            if (!(c[0] > b.x0 && c[0] < b.x1 && c[1] > b.y0 && c[1] < b.y1))
                return false;
        for (const Rect &w : m_.walls)
        {
            if (disc_touches(x1, y1, r, w) || disc_touches(x2, y2, r, w))
                return false;
            if (obb_touches(x1, y1, x2, y2, ux, uy, d, h, w))
                return false;
        }
        return true;
    }

private:
    static bool disc_touches(double x, double y, double r, const Rect &w)
    {
        const double cx = std::min(std::max(x, w.x0), w.x1), cy = std::min(std::max(y, w.y0), w.y1);
        const double ex = x - cx, ey = y - cy;
        return ex * ex + ey * ey <= r * r;
    }

    // Separating axis test of the object rectangle (centre line p1 -> p2, unit axis u, half width h) against an
    // axis-aligned rectangle; the four candidate axes are x, y, u and its normal. Touching (a zero gap) counts.
    static bool obb_touches(double x1, double y1, double x2, double y2, double ux, double uy, double d, double h,
                            const Rect &w)
    {
        const double cx = 0.5 * (x1 + x2), cy = 0.5 * (y1 + y2);
        const double half_len = 0.5 * d;
        const double wx = 0.5 * (w.x0 + w.x1), wy = 0.5 * (w.y0 + w.y1);
        const double hx = 0.5 * (w.x1 - w.x0), hy = 0.5 * (w.y1 - w.y0);
        const double tx = wx - cx, ty = wy - cy;
        // axis x and y: the oriented box's half extent along them
        const double ox = half_len * std::fabs(ux) + h * std::fabs(uy);
        const double oy = half_len * std::fabs(uy) + h * std::fabs(ux);
        if (std::fabs(tx) > hx + ox || std::fabs(ty) > hy + oy)
            return false;
        // axis u and its normal n = (-uy, ux): the axis-aligned box's half extent along them
        const double au = hx * std::fabs(ux) + hy * std::fabs(uy);
        const double an = hx * std::fabs(uy) + hy * std::fabs(ux);
        if (std::fabs(tx * ux + ty * uy) > half_len + au)
            return false;
        if (std::fabs(-tx * uy + ty * ux) > h + an)
            return false;
        return true;
    }

    MapSpec m_;
};

// ---- eq. 6.1 as OMPL's state cost ----

static double pair_cost(double x1, double y1, double x2, double y2, double ideal)
{
    return peer::distance_cost(std::hypot(x2 - x1, y2 - y1), ideal);
}

class DistanceCost : public ob::OptimizationObjective
{
public:
    DistanceCost(const ob::SpaceInformationPtr &si, double ideal) : ob::OptimizationObjective(si), ideal_(ideal)
    {
        description_ = "eq. 6.1 UAV distance cost";
    }

    ob::Cost stateCost(const ob::State *s) const override
    {
        const double *q = s->as<ob::RealVectorStateSpace::StateType>()->values;
        return ob::Cost(pair_cost(q[0], q[1], q[2], q[3], ideal_));
    }

    // An edge costs what its end state costs (the sum over a path's states then is its cost without the start).
    ob::Cost motionCost(const ob::State *, const ob::State *s2) const override
    {
        return stateCost(s2);
    }

private:
    double ideal_;
};

// ---- one run ----

struct Options
{
    std::string map;
    unsigned long seed = 1;
    int runs = 1;
    double time_limit = 30.0;
    double range = 0.0;  // 0: OMPL's default (a fifth of the space's maximum extent)
    double resolution = 0.01;
    double step = 0.25;
    bool verdicts = false;
};

static void run_one(const MapSpec &m, const Options &o, unsigned long seed)
{
    ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed));
    auto space = std::make_shared<ob::RealVectorStateSpace>(4);
    ob::RealVectorBounds bounds(4);
    bounds.setLow(0, m.border.x0), bounds.setHigh(0, m.border.x1);
    bounds.setLow(1, m.border.y0), bounds.setHigh(1, m.border.y1);
    bounds.setLow(2, m.border.x0), bounds.setHigh(2, m.border.x1);
    bounds.setLow(3, m.border.y0), bounds.setHigh(3, m.border.y1);
    space->setBounds(bounds);
    space->setLongestValidSegmentFraction(o.resolution / space->getMaximumExtent());

    og::SimpleSetup ss(space);
    auto si = ss.getSpaceInformation();
    auto checker = std::make_shared<PairChecker>(si, m);
    ss.setStateValidityChecker(checker);
    si->setMotionValidator(std::make_shared<ob::DiscreteMotionValidator>(si));
    ss.setOptimizationObjective(std::make_shared<DistanceCost>(si, m.ideal));

    ob::ScopedState<ob::RealVectorStateSpace> start(space), goal(space);
    const double hl = 0.5 * m.ideal;
    start[0] = m.sx - hl * std::cos(m.syaw), start[1] = m.sy - hl * std::sin(m.syaw);
    start[2] = m.sx + hl * std::cos(m.syaw), start[3] = m.sy + hl * std::sin(m.syaw);
    goal[0] = m.gx - hl * std::cos(m.gyaw), goal[1] = m.gy - hl * std::sin(m.gyaw);
    goal[2] = m.gx + hl * std::cos(m.gyaw), goal[3] = m.gy + hl * std::sin(m.gyaw);
    ss.setStartAndGoalStates(start, goal);

    auto planner = std::make_shared<og::TRRT>(si);
    if (o.range > 0)
        planner->setRange(o.range);
    ss.setPlanner(planner);
    ss.setup();  // outside the timing: the sampler, the nearest-neighbour structure, the motion resolution

    const auto t0 = ompl::time::now();
    const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(o.time_limit));
    const double elapsed = ompl::time::seconds(ompl::time::now() - t0);
    const bool success = status == ob::PlannerStatus::EXACT_SOLUTION;

    std::ostringstream out;
    out.precision(17);
    out << "{\"seed\": " << seed << ", \"success\": " << (success ? "true" : "false") << ", \"time\": " << elapsed
        << ", \"range\": " << planner->getRange() << ", \"resolution\": " << o.resolution;
    if (success)
    {
        const auto &path = *ss.getProblemDefinition()->getSolutionPath()->as<og::PathGeometric>();
        std::vector<std::array<double, 4>> q;
        for (std::size_t i = 0; i < path.getStateCount(); ++i)
        {
            const double *v = path.getState(i)->as<ob::RealVectorStateSpace::StateType>()->values;
            q.push_back({v[0], v[1], v[2], v[3]});
        }
        double nodes_cost = 0, resampled = 0;
        bool all_feasible = true;
        for (const auto &s : q)
        {
            nodes_cost += pair_cost(s[0], s[1], s[2], s[3], m.ideal);
            all_feasible = all_feasible && checker->feasible(s[0], s[1], s[2], s[3]);
        }
        resampled = pair_cost(q[0][0], q[0][1], q[0][2], q[0][3], m.ideal);
        for (std::size_t i = 1; i < q.size(); ++i)
        {
            const auto &a = q[i - 1], &b = q[i];
            const double w = std::max(std::hypot(b[0] - a[0], b[1] - a[1]), std::hypot(b[2] - a[2], b[3] - a[3]));
            const int n = std::max(1, static_cast<int>(std::ceil(w / o.step - 1e-9)));
            for (int k = 1; k <= n; ++k)
            {
                const double t = static_cast<double>(k) / n;
                resampled += pair_cost(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2]),
                                       a[3] + t * (b[3] - a[3]), m.ideal);
            }
        }
        out << ", \"path_nodes\": " << q.size() << ", \"path_cost_nodes\": " << nodes_cost
            << ", \"path_cost_resampled\": " << resampled << ", \"nodes_feasible\": "
            << (all_feasible ? "true" : "false") << ", \"path\": [";
        for (std::size_t i = 0; i < q.size(); ++i)
            out << (i ? ", " : "") << "[" << q[i][0] << ", " << q[i][1] << ", " << q[i][2] << ", " << q[i][3] << "]";
        out << "]";
    }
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
            if (a == "--seed")
                o.seed = std::stoul(value());
            else if (a == "--runs")
                o.runs = std::stoi(value());
            else if (a == "--time-limit")
                o.time_limit = std::stod(value());
            else if (a == "--range")
                o.range = std::stod(value());
            else if (a == "--resolution")
                o.resolution = std::stod(value());
            else if (a == "--verdicts")
                o.verdicts = true;
            else if (a.rfind("--", 0) == 0)
                throw std::runtime_error("unknown option " + a);
            else
                o.map = a;
        }
        if (o.map.empty() || o.runs < 1 || o.resolution <= 0)
            throw std::runtime_error(
                "usage: ompl_trrt MAP.yaml [--seed S] [--runs N] [--time-limit s] [--range m] [--resolution m]");
        const MapSpec m = read_map(o.map);
        ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
        if (o.verdicts)
        {
            auto space = std::make_shared<ob::RealVectorStateSpace>(4);
            space->setBounds(m.border.x0 - 1, m.border.x1 + 1);
            PairChecker checker(std::make_shared<ob::SpaceInformation>(space), m);
            return peer::print_verdicts(checker);
        }
        peer::run_each_seed_forked(o.runs, o.seed, [&](unsigned long seed) { run_one(m, o, seed); });
    }
    catch (const std::exception &e)
    {
        std::cerr << "ompl_trrt: " << e.what() << "\n";
        return 2;
    }
    return 0;
}
