// What dualcarry's two C++ peers (ompl_trrt.cpp on OMPL 1.5, ompl2_planners.cpp on OMPL 2.0) share, written once:
// the thesis's configuration cost (eq. 6.1), the `--verdicts` mode that lets the Python benches compare a peer's
// validity checker with dualcarry's world, and one forked child per seed (so that no run inherits another's
// state, OMPL's random generator included). Header-only; each peer has its own map model and checker.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <iostream>
#include <stdexcept>
#include <string>

namespace peer
{

// Eq. 6.1: c = ((d - l) * 10)^4 for UAV distance d and ideal distance l.
inline double distance_cost(double d, double ideal)
{
    const double e = (d - ideal) * 10.0;
    return (e * e) * (e * e);
}

// Reads configurations "x1 y1 x2 y2" from stdin and prints one verdict per line, 1 (feasible) or 0.
template <class Checker>
int print_verdicts(const Checker &checker)
{
    double x1, y1, x2, y2;
    std::string verdicts;
    while (std::cin >> x1 >> y1 >> x2 >> y2)
        verdicts += checker.feasible(x1, y1, x2, y2) ? "1\n" : "0\n";
    std::cout << verdicts;
    return 0;
}

// Calls run(seed) for seed, seed + 1, ... seed + runs - 1, each in a forked child; throws when one crashes.
template <class Run>
void run_each_seed_forked(int runs, unsigned long seed, Run run)
{
    for (int r = 0; r < runs; ++r)
    {
        std::cout.flush();
        const pid_t pid = fork();
        if (pid < 0)
            throw std::runtime_error("fork failed");
        if (pid == 0)
        {
            run(seed + r);
            std::_Exit(0);
        }
        int status = 0;
        waitpid(pid, &status, 0);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
            throw std::runtime_error("run with seed " + std::to_string(seed + r) + " crashed");
    }
}

} // namespace peer
