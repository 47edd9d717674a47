#include "granflow/solvers/Chute.hpp"

#include "granflow/Error.hpp"

namespace granflow::solvers {

ChuteProblem chute_problem(const Scene& s) {
    ChuteProblem p;
    p.material = s.material;
    p.model = s.model;
    p.chute = {s.chute.half_width_d, s.chute.wall_friction_deg, s.chute.nu_wall, s.chute.nu_center, s.chute.g};
    try {
        p.validate();  // coefficients are not loaded yet: only their check can fail
    } catch (BadInput& e) {
        if (e.key().rfind("coefficients.", 0) != 0) {
            e.add_context(s.where(e.key()));
            throw;
        }
    }
    const CoefficientSource source = scene_source(s, kA | kD);
    try {
        p.coefficients = source.at(s.material.phi_deg);
    } catch (Error& e) {
        e.add_context(concat(s.where("material.phi_deg"), ": material.phi_deg = ", s.material.phi_deg));
        throw;
    }
    if (s.average == Scene::Average::Full) p.full_average = scene_full_average(s);
    try {
        p.validate();
    } catch (BadInput& e) {
        e.add_context(s.where(e.key()));
        throw;
    }
    return p;
}

ChuteResult run_chute(const Scene& s, const std::vector<double>& sample_eta_d, int points, int max_points) {
    ChuteResult r;
    r.problem = chute_problem(s);
    const ChuteProblem& p = r.problem;
    for (double e : sample_eta_d)
        if (!(e >= 0 && e <= p.chute.half_width_d))
            throw BadInput("sample_eta_d", e, concat("[0, b/d = ", p.chute.half_width_d, "]"),
                           "a distance from the wall (0) to the centre, in particle diameters");
    r.rel_tol = s.chute.rel_tol;
    r.run = solve_chute_to_tolerance(p, r.rel_tol, points, max_points);
    std::vector<double> eta;
    for (double e : sample_eta_d) eta.push_back(e * p.material.d);
    r.samples = sample(p, r.run.solution, eta);
    const ChuteSolution& sol = r.run.solution;
    r.exy_over_eps_wall = p.closure_model().exy_over_eps(p.chute.nu_wall, sol.T_wall, sol.dudy_wall);
    return r;
}

}  // namespace granflow::solvers
