// Side-by-side driver: problems A-D of shared/benchmarks/planner-problems.md with the public
// C++ SBMPO library (github.com/JTylerBoylan/sbmpo), timed by the library's own timer
// (SearchResults::time_us). Uses only the library's public headers; contains none of its code.
//
// Usage: sbmpo_driver CASE REPEATS     (CASE: A0.10 A0.15 A0.20 A0.25 A0.30 B C D)
// Prints one line per run: case run time_us cost iterations exit_code path_edges
//
// The library's own models are used as they are: on A and B its heuristic (distance plus
// heading error) is not admissible for the distance cost and its goal test is that heuristic
// below the goal radius; on C its goal test is left at its default (heuristic <= 0.25 s), which
// reproduces the reference figures of shared/benchmarks/planner-problems.md (7.0 s, 1 250
// expansions); D matches the sheet exactly (6.5 s, 2 397 expansions).
#include <sbmpo/SBMPO.hpp>
#include <sbmpo/benchmarks/models/Obstacles2DModel.hpp>
#include <sbmpo/models/AckermannSteeringModel.hpp>
#include <sbmpo/models/DoubleIntegratorModel.hpp>
#include <sbmpo/models/UnicycleSteeringModel.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

using namespace sbmpo;
using namespace sbmpo_models;
using namespace sbmpo_benchmarks;

static const float kPi = 3.14159265358979f;

static void report(const std::string &name, int run, SBMPO &planner)
{
    std::printf("%s %d %ld %.4f %u %d %zu\n", name.c_str(), run, (long)planner.time_us(),
                planner.cost(), (unsigned)planner.results()->iteration,
                (int)planner.exit_code(), planner.state_path().size() - 1);
}

int main(int argc, char **argv)
{
    if (argc < 3)
    {
        std::fprintf(stderr, "usage: %s CASE REPEATS\n", argv[0]);
        return 2;
    }
    const std::string name = argv[1];
    const int repeats = std::atoi(argv[2]);
    SearchParameters p;
    std::shared_ptr<Model> model;

    if (name[0] == 'A' || name == "B")
    {
        auto m = std::make_shared<Obstacle2DModel<UnicycleSteeringModel>>();
        m->set_horizon_time(0.5f);
        m->set_body_radius(0.125f);
        m->set_goal_threshold(0.5f);
        m->set_map_bounds({-10.f, -10.f, 10.f, 10.f});
        if (name[0] == 'A')
        {
            const float r = std::stof(name.substr(1));
            m->set_obstacles({{0.f, 0.f, 2.5f}});
            p.start_state = {-5.f, -5.f, 0.f};
            p.goal_state = {5.f, 5.f, 0.f};
            p.grid_resolution = {r, r, kPi / 32.f};
            for (float v : {0.5f, 0.75f, 1.0f})
                for (int k = -4; k <= 4; ++k)
                    p.fixed_samples.push_back({v, k * kPi / 16.f});
        }
        else
        {
            m->set_obstacles({{0.f, 0.f, 0.5f}, {-1.5f, 1.0f, 0.4f}, {1.2f, -1.3f, 0.45f},
                              {1.5f, 1.5f, 0.4f}, {-1.0f, -1.8f, 0.35f}});
            p.start_state = {-3.f, -3.f, 0.f};
            p.goal_state = {3.f, 3.f, 0.f};
            p.grid_resolution = {0.1f, 0.1f, kPi / 36.f};
            p.max_iterations = 5000;
            p.max_generations = 100;
            for (float v : {0.5f, 1.0f})
                for (float u : {-0.3927f, -0.1963f, 0.f, 0.1963f, 0.3927f})
                    p.fixed_samples.push_back({v, u});
        }
        model = m;
    }
    else if (name == "C")
    {
        auto m = std::make_shared<Obstacle2DModel<AckermannSteeringModel>>();
        m->set_horizon_time(0.5f);
        m->set_body_radius(0.5f);
        // goal test left at the library default (heuristic <= 0.25 s): reproduces the
        // reference figures of planner-problems.md (7.0 s, 1 250 expansions)
        m->set_map_bounds({-20.f, -20.f, 20.f, 20.f});
        m->set_obstacles({{-3.f, -4.f, 1.5f}, {2.f, 3.f, 2.0f}, {4.f, -3.f, 1.2f}, {-4.f, 3.f, 1.8f}});
        p.start_state = {-10.f, -10.f, kPi / 4.f, 0.f, 0.f};
        p.goal_state = {10.f, 10.f, 0.f, 0.f, 0.f};
        p.grid_resolution = {0.1f, 0.1f, 0.015f, 0.f, 0.f};
        p.max_iterations = 50000;
        p.max_generations = 50;
        for (float dv : {2.5f, 0.f, -1.25f})
            for (float dg : {0.523f, 0.f, -0.523f})
                p.fixed_samples.push_back({dv, dg});
        model = m;
    }
    else if (name == "D")
    {
        auto m = std::make_shared<DoubleIntegratorModel>();
        m->set_horizon_time(0.25f);
        m->set_goal_threshold_x(0.05f);
        m->set_goal_threshold_v(0.05f);
        p.start_state = {-10.f, 0.f};
        p.goal_state = {0.f, 0.f};
        p.grid_resolution = {0.01f, 0.025f};
        p.max_iterations = 50000;
        p.max_generations = 100;
        for (int k = 0; k < 7; ++k)
            p.fixed_samples.push_back({-1.f + k / 3.f});
        model = m;
    }
    else
    {
        std::fprintf(stderr, "unknown case %s\n", name.c_str());
        return 2;
    }
    SBMPO planner(model);
    for (int run = 0; run < repeats; ++run)
    {
        planner.run(p);
        report(name, run, planner);
    }
    return 0;
}
