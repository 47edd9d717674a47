// The solvers from Python (issue 14): granflow.shear, granflow.chute and granflow.sweep take a
// scene (a TOML file, or None for the defaults) and `set`, a dict of scene keys to values, as
// --set does on the command line. The solves run with the GIL released; every table is read once
// per process (a TableCache shared by all calls, with its own lock).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "granflow/base/Error.hpp"
#include "granflow/app/Chute.hpp"
#include "granflow/problems/chute/ChuteSolver.hpp"
#include "granflow/app/Record.hpp"
#include "granflow/app/Scene.hpp"
#include "granflow/app/Shear.hpp"
#include "granflow/app/Sweeps.hpp"
#include "granflow/app/Writers.hpp"

namespace py = pybind11;
using namespace granflow;
using namespace granflow::solvers;

// module.cpp's one conversion of the numeric arguments: a TypeError (granflow.InputTypeError)
// naming the argument for a bool, text, bytes, complex or a buffer of anything but floats.
py::array real_array(const py::handle& x, const std::string& name, const char* allowed);
long long integer_number(const py::handle& x, const std::string& name);

namespace {

const std::shared_ptr<TableCache>& tables() {
    static const auto cache = std::make_shared<TableCache>();
    return cache;
}

// A Python value as one TOML value, as --set takes it: numbers in their shortest exact form,
// strings quoted (JSON's escapes are TOML's), lists as arrays.
std::string toml_value(const std::string& key, const py::handle& v) {
    if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
    if (py::isinstance<py::int_>(v)) return std::string(py::str(v));
    if (py::isinstance<py::float_>(v)) return shortest_text(v.cast<double>());
    if (py::isinstance<py::str>(v)) return nlohmann::json(v.cast<std::string>()).dump();
    if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
        std::string out = "[";
        for (const auto& x : v) out += (out.size() > 1 ? ", " : "") + toml_value(key, x);
        return out + "]";
    }
    if (py::hasattr(v, "dtype") && py::hasattr(v, "item")) return toml_value(key, v.attr("item")());  // numpy scalar
    throw BadInput(key, std::string(py::repr(v)), "a number, a string, a bool or a list of them", {},
                   "is not a value a scene key takes");
}

std::vector<std::string> overrides_of(const py::dict& set) {
    std::vector<std::string> out;
    for (auto [k, v] : set) {
        const std::string key = py::str(k);
        out.push_back(key + "=" + toml_value(key, v));
    }
    return out;
}

// The scene's text and name: a file, or none (every key at its default).
std::pair<std::string, std::string> scene_text(const py::object& scene) {
    if (scene.is_none()) return {"", "<defaults>"};
    const std::string path = py::str(py::module_::import("os").attr("fspath")(scene));
    return {read_scene_file(path), path};
}

Scene scene_of(const py::object& scene, const py::dict& set) {
    const auto [text, source] = scene_text(scene);
    Scene s = parse_scene(text, source, overrides_of(set));
    s.tables = tables();
    return s;
}

// JSON as Python objects: dicts (in order), lists, floats, ints, strings, bools, None.
py::object to_python(const nlohmann::ordered_json& j) {
    if (j.is_object()) {
        py::dict d;
        for (const auto& [k, v] : j.items()) d[py::str(k)] = to_python(v);
        return d;
    }
    if (j.is_array()) {
        py::list l;
        for (const auto& v : j) l.append(to_python(v));
        return l;
    }
    if (j.is_boolean()) return py::bool_(j.get<bool>());
    if (j.is_number_integer()) return py::int_(j.get<std::int64_t>());
    if (j.is_number()) return py::float_(j.get<double>());
    if (j.is_string()) return py::str(j.get<std::string>());
    return py::none();
}

py::array_t<double> array_of(const std::vector<double>& v) { return py::array_t<double>(v.size(), v.data()); }

py::dict columns_of(const ColumnTable& t) {
    py::dict d;
    for (const auto& c : t) d[py::str(c.name)] = array_of(c.values);
    return d;
}

// What granflow.chute returns: the result, its summary.json, its profile, and samples between
// the nodes at the solve's accuracy.
struct PyChute {
    ChuteResult result;
    RunRecord record;
    py::object summary() const { return to_python(chute_summary(result, record)); }
    py::dict profile() const { return columns_of(profile_table(result)); }
    py::dict sample(const py::handle& eta_in) const {
        using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
        const Array eta_over_d =
            Array::ensure(real_array(eta_in, "eta_over_d", "real numbers: a list or array of distances eta/d"));
        const double d = result.problem.material.d, b = result.problem.chute.half_width_d;
        std::vector<double> eta;
        for (py::ssize_t i = 0; i < eta_over_d.size(); ++i) {
            const double e = eta_over_d.data()[i];
            if (!(e >= 0 && e <= b))
                throw BadInput(concat("eta_over_d[", i, "]"), e, concat("[0, b/d = ", b, "]"),
                               "a distance from the wall (0) to the centre, in particle diameters");
            eta.push_back(e * d);
        }
        std::vector<ChuteSample> s;
        {
            py::gil_scoped_release free;
            s = solvers::sample(result.problem, result.run.solution, eta);
        }
        std::vector<double> u, T, nu;
        for (const auto& x : s) u.push_back(x.u_minus_us), T.push_back(x.T), nu.push_back(x.nu);
        py::dict out;
        std::vector<double> e(eta_over_d.data(), eta_over_d.data() + eta_over_d.size());
        out["eta_over_d"] = array_of(e), out["u_minus_us"] = array_of(u), out["T"] = array_of(T), out["nu"] = array_of(nu);
        return out;
    }
};

struct PyShear {
    ShearResult result;
    RunRecord record;
    py::object summary() const { return to_python(shear_summary(result, record)); }
    py::object table(const std::vector<ShearState>& v) const {
        return v.empty() ? py::object(py::none()) : py::object(columns_of(sweep_table(v, result.restitution.has_value())));
    }
};

PyChute py_chute(const py::object& scene, const py::dict& set, const py::handle& points_in, const py::handle& max_in) {
    const long long points = integer_number(points_in, "points"), max_points = integer_number(max_in, "max_points");
    if (points < 17 || points > 200001 || points % 2 == 0)
        throw BadInput("points", static_cast<double>(points), "odd integers in [17, 200001]",
                       "the extrapolation's meshes share the nodes of N only for odd N");
    if (max_points < points || max_points > 1000001)
        throw BadInput("max_points", static_cast<double>(max_points), concat("[points = ", points, ", 1000001]"));
    const Scene s = scene_of(scene, set);
    PyChute r;
    r.record = make_record(s, "granflow.chute (Python)", "chute");
    py::gil_scoped_release free;
    r.result = run_chute(s, {}, static_cast<int>(points), static_cast<int>(max_points));
    return r;
}

PyShear py_shear(const py::object& scene, const py::dict& set) {
    const Scene s = scene_of(scene, set);
    PyShear r;
    r.record = make_record(s, "granflow.shear (Python)", "shear");
    py::gil_scoped_release free;
    r.result = run_shear(s);
    return r;
}

// An axis from a dict entry: a "start:stop:count[:log]" or "a,b,c" string as --vary takes it, or
// a list (or array) of values.
SweepAxis axis_of(const std::string& key, const py::handle& v) {
    if (py::isinstance<py::str>(v)) return parse_vary(key + "=" + v.cast<std::string>());
    if (!py::isinstance<py::list>(v) && !py::isinstance<py::tuple>(v) && !py::isinstance<py::array>(v))
        throw BadInput(key, std::string(py::repr(v)), "a list (or array) of values, or \"a,b,c\" or \"start:stop:count[:log]\"",
                       {}, "is not a list of values to vary");
    std::string list;
    for (const auto& x : v) list += (list.empty() ? "" : ",") + toml_value(key, x);
    if (list.empty()) throw BadInput(key, "[]", "a list of values or \"start:stop:count[:log]\"", {}, "has no values");
    return parse_vary(key + "=" + list);
}

py::dict py_sweep(const py::object& scene, const py::dict& vary, const py::dict& set, const std::string& problem,
                  const py::handle& threads_in, const std::string& shard) {
    const long long threads = integer_number(threads_in, "threads");
    const auto [text, source] = scene_text(scene);
    std::vector<SweepAxis> axes;
    for (auto [k, v] : vary) axes.push_back(axis_of(py::str(k), v));
    if (threads < 0 || threads > 1024) throw BadInput("threads", static_cast<double>(threads), "[0, 1024]", "0 is every core");
    SweepOptions o;
    o.threads = static_cast<int>(threads);
    try {
        o.shard = parse_shard(shard);
    } catch (BadInput& e) {
        e.rename("shard");
        throw;
    }
    const SweepPlan plan = [&] {
        try {
            return plan_sweep(problem, text, source, overrides_of(set), axes);
        } catch (BadInput& e) {
            if (e.key() == "--problem") e.rename("problem");
            throw;
        }
    }();
    std::atomic<bool> stop{false};
    bool interrupted = false;
    o.stop = &stop;
    o.on_progress = [&](const SweepProgress&) {  // Ctrl-C: Python's signal check, with the GIL
        py::gil_scoped_acquire held;
        if (PyErr_CheckSignals() != 0) interrupted = true, stop = true;
    };
    SweepOutcome r;
    {
        py::gil_scoped_release free;
        r = run_sweep(plan, o);
    }
    if (interrupted) throw py::error_already_set();
    py::dict out;
    for (const auto& c : sweep_columns(plan.axes, r.rows)) {
        if (c.name == "case") {  // integers, as in sweep.h5
            py::array_t<std::int64_t> index(static_cast<py::ssize_t>(r.rows.size()));
            for (std::size_t i = 0; i < r.rows.size(); ++i) index.mutable_data()[i] = r.rows[i].index;
            out["case"] = index;
        } else if (c.text) {  // str objects: one long error message does not widen every row
            py::list l;
            for (const auto& t : c.texts) l.append(py::str(t));
            out[py::str(c.name)] = py::module_::import("numpy").attr("array")(l, py::arg("dtype") = "O");
        } else {
            out[py::str(c.name)] = array_of(c.numbers);
        }
    }
    return out;
}

}  // namespace

void bind_solvers(py::module_& m) {
    py::class_<PyChute>(m, "ChuteResult", "a vertical-chute solve (§4) to the scene's chute.rel_tol")
        .def_property_readonly("summary", &PyChute::summary, "summary.json as a dict (the same keys, with the record)")
        .def_property_readonly("profile", &PyChute::profile,
                               "the profiles from the wall to the centre, as profile.csv: eta_over_d, y_over_d, "
                               "u_minus_us [m/s], T [m^2/s^2], nu, S [Pa]")
        .def("sample", &PyChute::sample, py::arg("eta_over_d"),
             "u_minus_us, T and nu at distances eta/d from the wall (an array), between the nodes at the solve's accuracy");
    py::class_<PyShear>(m, "ShearResult", "steady simple shear (§3)")
        .def_property_readonly("summary", &PyShear::summary, "summary.json as a dict")
        .def_property_readonly("sweep_nu", [](const PyShear& r) { return r.table(r.result.by_nu); },
                               "shear.sweep_nu's states as arrays (None when the scene has no sweep_nu)")
        .def_property_readonly("sweep_shear_rate", [](const PyShear& r) { return r.table(r.result.by_rate); },
                               "shear.sweep_shear_rate's states as arrays (None when not asked)");
    m.def("chute", &py_chute, py::arg("scene") = py::none(), py::arg("set") = py::dict(), py::arg("points") = 101,
          py::arg("max_points") = 200001,
          "solves a scene's vertical chute (a TOML file, or None for the defaults; `set` overrides scene keys, "
          "{'chute.half_width_d': 20}) to its chute.rel_tol");
    m.def("shear", &py_shear, py::arg("scene") = py::none(), py::arg("set") = py::dict(),
          "solves a scene's steady simple shear, its sweeps and Figure 7");
    m.def("sweep", &py_sweep, py::arg("scene") = py::none(), py::arg("vary") = py::dict(), py::arg("set") = py::dict(),
          py::arg("problem") = "", py::arg("threads") = 0, py::arg("shard") = "1/1",
          "runs the grid of cases `vary` ({key: [values] or 'start:stop:count[:log]'}, the Cartesian product, the "
          "last key fastest) on `threads` threads (0: every core), as granflow sweep; returns the columns of "
          "sweep.csv as numpy arrays: case, the varied keys, status, error_kind, error, the summary's scalars");
}
