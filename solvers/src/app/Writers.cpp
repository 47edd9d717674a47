#include "granflow/app/Writers.hpp"

#include <cmath>

#include <filesystem>
#include <iomanip>
#include <sstream>

#include "granflow/base/Error.hpp"
#include "granflow/io/Hdf5File.hpp"

namespace granflow::solvers {

namespace {

// Flattens a JSON object into HDF5 attributes "prefix.key": numbers as doubles, the rest as text.
void flatten(Hdf5File& f, const std::string& prefix, const nlohmann::ordered_json& j) {
    if (j.is_object()) {
        for (const auto& [k, v] : j.items()) flatten(f, prefix.empty() ? k : prefix + "." + k, v);
    } else if (j.is_number()) {
        f.set_attribute(prefix, j.get<double>());
    } else if (j.is_string()) {
        f.set_attribute(prefix, j.get<std::string>());
    } else if (!j.is_null()) {
        f.set_attribute(prefix, j.dump());
    }
}

std::string final_path(const OutputSet& out, const std::string& name) {
    return (std::filesystem::path(out.dir()) / name).string();
}

}  // namespace

void write_h5(OutputSet& out, const std::string& name, const std::function<void(Hdf5File&)>& fill) {
    try {
        Hdf5File f = Hdf5File::create(out.stage(name));
        fill(f);
        f.close();
    } catch (OutputError& e) {
        e.set_path(final_path(out, name));
        throw;
    }
}

std::string to_csv(const ColumnTable& t) {
    std::ostringstream csv;
    csv << std::setprecision(17);
    for (std::size_t c = 0; c < t.size(); ++c) csv << (c ? "," : "") << t[c].name;
    csv << "\n";
    const std::size_t n = t.empty() ? 0 : t.front().values.size();
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t c = 0; c < t.size(); ++c) csv << (c ? "," : "") << t[c].values[i];
        csv << "\n";
    }
    return csv.str();
}

void write_record_attributes(Hdf5File& f, const RunRecord& rec) { write_record_attributes(f, to_json(rec)); }

void write_record_attributes(Hdf5File& f, const nlohmann::ordered_json& record) {
    flatten(f, "record", record);
    f.set_attribute("record_json", record.dump());
}

std::vector<std::string> write_table(OutputSet& out, const std::string& stem, const ColumnTable& t,
                                     const RunRecord& rec, const nlohmann::ordered_json& attributes) {
    out.write_text(stem + ".csv", to_csv(t));
    write_h5(out, stem + ".h5", [&](Hdf5File& f) {
        for (const auto& c : t) {
            f.write(c.name, c.values);
            f.set_attribute("unit:" + c.name, c.unit);
        }
        flatten(f, "", attributes);
        write_record_attributes(f, rec);
    });
    return {final_path(out, stem + ".csv"), final_path(out, stem + ".h5")};
}

ColumnTable profile_table(const ChuteResult& r) {
    const auto& s = r.run.solution;
    const double b = s.y.back(), d = r.problem.material.d;
    ColumnTable t = {{"eta_over_d", "-", {}}, {"y_over_d", "-", {}}, {"u_minus_us", "m/s", {}},
                     {"T", "m^2/s^2", {}},    {"nu", "-", {}},       {"S", "Pa", {}}};
    const bool slip = !std::isnan(s.slip_velocity);
    if (slip) t.push_back({"u", "m/s", {}});  // u itself, with a slip law
    for (std::size_t i = s.y.size(); i-- > 0;) {  // from the wall to the centre
        const double v[] = {(b - s.y[i]) / d, s.y[i] / d, s.u_minus_us[i], s.T[i], s.nu[i], s.S[i],
                            s.u_minus_us[i] + s.slip_velocity};
        for (std::size_t c = 0; c < t.size(); ++c) t[c].values.push_back(v[c]);
    }
    return t;
}

nlohmann::ordered_json chute_summary(const ChuteResult& r, const RunRecord& rec) {
    const auto& p = r.problem;
    const auto& sol = r.run.solution;
    const double d = p.material.d;
    nlohmann::ordered_json j;
    j["scene"] = rec.scene;
    j["phi_deg"] = p.material.phi_deg;
    j["half_width_d"] = p.chute.half_width_d;
    j["A"] = p.coefficients.A;
    j["D"] = p.coefficients.D;
    j["a_Pa"] = sol.a;
    j["a0_Pa"] = sol.a0;
    j["nu_center"] = sol.nu_center;
    j["nu_mean"] = sol.nu_mean;
    j["T_wall"] = sol.T_wall;
    j["nu_wall"] = sol.nu.back();
    j["dudy_wall"] = sol.dudy_wall;
    j["exy_over_eps_wall"] = r.exy_over_eps_wall;
    j["u_center_minus_us"] = sol.u_minus_us.front();
    if (!std::isnan(sol.slip_velocity)) {
        j["slip_velocity"] = sol.slip_velocity;
        j["mass_flux_kg_m_s"] = sol.mass_flux;
        j["mean_velocity"] = sol.mean_velocity;
    }
    if (r.flux_solves > 0) {
        j["target_mass_flux_kg_m_s"] = r.target_mass_flux;
        j["flux_solves"] = r.flux_solves;
    }
    j["delta_u_d"] = r.run.layers.u / d;
    j["delta_nu_d"] = r.run.layers.nu / d;
    j["delta_T_d"] = r.run.layers.T / d;
    j["grid_points"] = sol.y.size();
    j["grid_points_fine"] = 2 * sol.y.size() - 1;
    j["grid_points_estimate"] = r.run.levels.empty() ? (sol.y.size() + 1) / 2 : r.run.levels.front();
    j["grid_points_levels"] = r.run.levels;
    j["extrapolation_order"] = r.run.order;
    j["error_estimate"] = r.run.error_estimate;
    j["error_bound"] = r.run.error_bound;
    j["rel_tol"] = r.rel_tol;
    j["iterations"] = sol.iterations;
    if (!r.samples.empty()) {
        j["samples"] = nlohmann::ordered_json::array();
        for (const auto& x : r.samples)
            j["samples"].push_back({{"eta_over_d", x.eta / d}, {"u_minus_us", x.u_minus_us}, {"T", x.T}, {"nu", x.nu}});
    }
    j["record"] = to_json(rec);
    return j;
}

void write_chute(OutputSet& out, const ChuteResult& r, const RunRecord& rec, const std::string& prefix) {
    const ColumnTable t = profile_table(r);
    out.write_text(prefix + "profile.csv", to_csv(t));
    write_h5(out, prefix + "result.h5", [&](Hdf5File& f) {
        for (const auto& c : t) {
            f.write(c.name, c.values);
            f.set_attribute("unit:" + c.name, c.unit);
        }
        const auto& sol = r.run.solution;
        f.set_attribute("a_Pa", sol.a);
        f.set_attribute("a0_Pa", sol.a0);
        f.set_attribute("nu_center", sol.nu_center);
        if (!std::isnan(sol.slip_velocity)) {
            f.set_attribute("slip_velocity", sol.slip_velocity);
            f.set_attribute("mass_flux_kg_m_s", sol.mass_flux);
            f.set_attribute("mean_velocity", sol.mean_velocity);
        }
        f.set_attribute("error_estimate", r.run.error_estimate);
        f.set_attribute("error_bound", r.run.error_bound);
        f.set_attribute("paper", std::string("Savage 1998 §4, (4.4)-(4.11)"));
        write_record_attributes(f, rec);
    });
    nlohmann::ordered_json j = chute_summary(r, rec);
    j["files"] = {final_path(out, prefix + "profile.csv"), final_path(out, prefix + "result.h5")};
    out.write_text(prefix + "summary.json", j.dump(2) + "\n");
}

ColumnTable sweep_table(const std::vector<ShearState>& v, bool kinetic) {
    ColumnTable t = {{"nu", "-", {}},
                     {"shear_rate", "1/s", {}},
                     {"T", "m^2/s^2", {}},
                     {"a_Pa", "Pa", {}},
                     {"shear_stress_Pa", "Pa", {}},
                     {"normal_stress_Pa", "Pa", {}},
                     {"stress_ratio", "-", {}},
                     {"exy_over_eps", "-", {}}};
    if (kinetic) t.push_back({"kinetic_stress_ratio", "-", {}});
    for (const auto& s : v) {
        const double x[] = {s.nu, s.shear_rate, s.T, s.a, s.shear_stress, s.a, s.stress_ratio, s.exy_over_eps,
                            s.kinetic_stress_ratio};
        for (std::size_t c = 0; c < t.size(); ++c) t[c].values.push_back(x[c]);
    }
    return t;
}

ColumnTable figure7_table(const ShearResult& r) {
    ColumnTable t = {{"nu", "-", r.fig7_nu}};
    for (std::size_t k = 0; k < r.fig7_phi_deg.size(); ++k)
        t.push_back({concat("savage_phi", r.fig7_phi_deg[k]), "-", r.fig7_savage[k]});
    for (std::size_t k = 0; k < r.fig7_restitution.size(); ++k)
        t.push_back({concat("kinetic_e", r.fig7_restitution[k]), "-", r.fig7_kinetic[k]});
    return t;
}

nlohmann::ordered_json shear_summary(const ShearResult& r, const RunRecord& rec) {
    nlohmann::ordered_json j;
    const auto& st = r.state;
    j["scene"] = rec.scene;
    if (rec.inputs.is_object() && rec.inputs.contains("material")) {  // a sweep's rows pass no record
        j["material"] = rec.inputs["material"];
        j["model"] = rec.inputs["model"];
    }
    j["A"] = r.coefficients.A;
    j["D"] = r.coefficients.D;
    j["nu"] = st.nu;
    j["shear_rate"] = st.shear_rate;
    j["T"] = st.T;
    j["shear_stress_Pa"] = st.shear_stress;
    j["normal_stress_Pa"] = st.a;
    j["stress_ratio"] = st.stress_ratio;
    j["exy_over_eps"] = st.exy_over_eps;
    j["energy_residual"] = st.energy_residual;
    if (r.restitution) {
        j["restitution"] = *r.restitution;
        j["kinetic_stress_ratio"] = st.kinetic_stress_ratio;
    }
    j["record"] = to_json(rec);
    return j;
}

void write_shear(OutputSet& out, const ShearResult& r, const RunRecord& rec, const std::string& prefix) {
    const bool kinetic = r.restitution.has_value();
    const nlohmann::ordered_json attrs = {{"paper", "Savage 1998 §3, (3.2)-(3.5)"}};
    std::vector<std::string> files;
    auto add = [&](const std::vector<std::string>& f) { files.insert(files.end(), f.begin(), f.end()); };
    if (!r.by_nu.empty()) add(write_table(out, prefix + "shear-sweep-nu", sweep_table(r.by_nu, kinetic), rec, attrs));
    if (!r.by_rate.empty())
        add(write_table(out, prefix + "shear-sweep-rate", sweep_table(r.by_rate, kinetic), rec, attrs));
    if (!r.fig7_nu.empty()) {
        out.write_text(prefix + "fig07-stress-ratio.csv", to_csv(figure7_table(r)));
        files.push_back(final_path(out, prefix + "fig07-stress-ratio.csv"));
    }
    nlohmann::ordered_json j = shear_summary(r, rec);
    j["files"] = files;  // the data files; summary.json is this file
    out.write_text(prefix + "summary.json", j.dump(2) + "\n");
}

}  // namespace granflow::solvers
