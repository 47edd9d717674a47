#include "granflow/solvers/Scene.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <toml++/toml.h>

#include "granflow/DataFiles.hpp"
#include "granflow/Error.hpp"
#include "granflow/solvers/Record.hpp"
#include "granflow/FrictionAngle.hpp"

namespace granflow::solvers {

namespace {

std::string text_of(const toml::node& n) {
    if (auto s = n.as_string()) return concat('"', s->get(), '"');
    if (auto a = n.as_array()) {
        std::string out = "[";
        for (std::size_t i = 0; i < a->size(); ++i) out += (i ? ", " : "") + text_of(*a->get(i));
        return out + "]";
    }
    if (n.as_table()) return "{...}";
    if (auto i = n.as_integer()) return concat(i->get());
    if (auto f = n.as_floating_point()) return concat(f->get());
    if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
    return concat("(a ", n.type(), ")");
}

// "key = value is not <what>; allowed: <allowed>".
[[noreturn]] void wrong(const std::string& key, const toml::node& n, const std::string& what, const std::string& allowed) {
    throw BadInput(key, text_of(n), allowed, {}, "is not " + what);
}

double number(const std::string& key, const toml::node& n, const std::string& range) {
    if (auto i = n.as_integer()) return static_cast<double>(i->get());
    if (auto f = n.as_floating_point()) return f->get();
    wrong(key, n, "a number", range);
}

std::string word(const std::string& key, const toml::node& n, const std::string& allowed) {
    if (auto s = n.as_string()) return s->get();
    wrong(key, n, "a string", allowed);
}

std::vector<double> numbers(const std::string& key, const toml::node& n, const std::string& range) {
    auto a = n.as_array();
    if (!a) wrong(key, n, "an array of numbers", range);
    std::vector<double> v;
    for (const auto& e : *a) v.push_back(number(key, e, range));
    return v;
}

// A number, or "kinetic" (none) for the kinetic-theory form `equation`.
std::optional<double> number_or_kinetic(const std::string& key, const toml::node& n, const std::string& equation) {
    if (auto w = n.as_string()) {
        if (w->get() != "kinetic") wrong(key, n, "a number in (0, inf) or \"kinetic\"", "(0, inf) or \"kinetic\" " + equation);
        return std::nullopt;
    }
    return number(key, n, "(0, inf) or \"kinetic\" " + equation);
}

Sweep sweep(const std::string& key, const toml::node& n, const std::string& range) {
    const auto v = numbers(key, n, range);
    if (v.size() != 3 || v[2] != std::floor(v[2]) || !(v[2] >= 2 && v[2] <= 10000) || !(v[0] < v[1]))
        wrong(key, n, "[min, max, points] with min < max and an integer number of points in [2, 10000]", range);
    return {v[0], v[1], static_cast<int>(v[2])};
}

// A path a scene file gives, relative to that file's folder (origin "scene 'file'"); one from
// --set stays relative to the working directory.
std::string scene_path(const std::string& origin, std::string path) {
    if (!path.empty() && path[0] != '/' && origin.rfind("scene '", 0) == 0) {
        const std::filesystem::path f(origin.substr(7, origin.size() - 8));
        if (f.has_parent_path()) path = (f.parent_path() / path).string();
    }
    return path;
}

// The scene's keys: section, name, and how a TOML value sets it (type checked here; ranges are
// checked once the whole scene is known, because some depend on others).
struct Key {
    const char* section;
    const char* name;
    std::function<void(Scene&, const std::string&, const toml::node&)> set;
};

// The [chute] keys (keys() appends them): the geometry, the tolerance, and the closure, control
// and slip modes of issue 15 with their parameters.
std::vector<Key> chute_keys() {
    return {
        {"chute", "half_width_d", [](Scene& s, auto& key, auto& n) { s.chute.half_width_d = number(key, n, "(0, 1e5]"); }},
        {"chute", "wall_friction_deg",
         [](Scene& s, auto& key, auto& n) { s.chute.wall_friction_deg = number(key, n, "(0, arctan(sin phi)] deg"); }},
        {"chute", "nu_wall", [](Scene& s, auto& key, auto& n) { s.chute.nu_wall = number(key, n, "(nu0, nu_center)"); }},
        {"chute", "nu_center", [](Scene& s, auto& key, auto& n) { s.chute.nu_center = number(key, n, "(nu_wall, nu_inf)"); }},
        {"chute", "g", [](Scene& s, auto& key, auto& n) { s.chute.g = number(key, n, "(0, inf) m/s^2"); }},
        {"chute", "rel_tol", [](Scene& s, auto& key, auto& n) { s.chute.rel_tol = number(key, n, "[1e-12, 1e-2]"); }},
        {"chute", "closure",
         [](Scene& s, auto& key, auto& n) {
             const auto w = word(key, n, "\"nu_center\" or \"a0\"");
             if (w == "nu_center") s.chute.closure = ChuteClosure::NuCenter;
             else if (w == "a0") s.chute.closure = ChuteClosure::A0;
             else wrong(key, n, "one of the closures", "\"nu_center\" (nu_c given, the paper's), \"a0\" (material.a0 given)");
         }},
        {"chute", "control",
         [](Scene& s, auto& key, auto& n) {
             const auto w = word(key, n, "\"nu_wall\" or \"mass_flux\"");
             if (w == "nu_wall") s.chute.control = ChuteControl::NuWall;
             else if (w == "mass_flux") s.chute.control = ChuteControl::MassFlux;
             else wrong(key, n, "one of the controls", "\"nu_wall\" (nu_w given, the paper's), \"mass_flux\" (chute.mass_flux given)");
         }},
        {"chute", "mass_flux", [](Scene& s, auto& key, auto& n) { s.chute.mass_flux = number(key, n, "(0, 1e9] kg/(m s)"); }},
        {"chute", "slip",
         [](Scene& s, auto& key, auto& n) {
             using L = WallSlip::Law;
             const auto w = word(key, n, "a slip law");
             if (w == "none") s.chute.slip.law = L::None;
             else if (w == "given") s.chute.slip.law = L::Given;
             else if (w == "navier") s.chute.slip.law = L::Navier;
             else if (w == "johnson-jackson") s.chute.slip.law = L::JohnsonJackson;
             else wrong(key, n, "one of the slip laws", "\"none\", \"given\", \"navier\", \"johnson-jackson\"");
         }},
        {"chute", "slip_velocity", [](Scene& s, auto& key, auto& n) { s.chute.slip.velocity = number(key, n, "[0, 1e6] m/s"); }},
        {"chute", "slip_length_d", [](Scene& s, auto& key, auto& n) { s.chute.slip.length_d = number(key, n, "[0, 1e6]"); }},
        {"chute", "specularity", [](Scene& s, auto& key, auto& n) { s.chute.slip.specularity = number(key, n, "(0, 1]"); }},
        {"chute", "wall_restitution",
         [](Scene& s, auto& key, auto& n) { s.chute.slip.restitution = number(key, n, "[0, 1]"); }},
    };
}

const std::vector<Key>& keys() {
    static const std::vector<Key> k = [] {
        std::vector<Key> v = {
            {"material", "phi_deg", [](Scene& s, auto& key, auto& n) { s.material.phi_deg = number(key, n, "[0.01, 90] deg"); }},
            {"material", "rho_s", [](Scene& s, auto& key, auto& n) { s.material.rho_s = number(key, n, "(0, 1e6] kg/m^3"); }},
            {"material", "d", [](Scene& s, auto& key, auto& n) { s.material.d = number(key, n, "(0, 10] m"); }},
            {"material", "nu0", [](Scene& s, auto& key, auto& n) { s.material.nu0 = number(key, n, "[0, nu_inf)"); }},
            {"material", "nu_inf", [](Scene& s, auto& key, auto& n) { s.material.nu_inf = number(key, n, "(nu0, 1]"); }},
            {"material", "a0", [](Scene& s, auto& key, auto& n) { s.material.a0 = number(key, n, "[0, inf) Pa"); }},
            {"model", "coefficients",
             [](Scene& s, auto& key, auto& n) {
                 const auto w = word(key, n, "\"table\" or \"exact\"");
                 if (w != "table" && w != "exact") wrong(key, n, "one of the sources", "\"table\", \"exact\"");
                 s.coefficients = CoefficientSource::parse_kind(w);
             }},
            {"model", "table",
             [](Scene& s, auto& key, auto& n) {
                 const auto w = word(key, n, "a path to a coefficient table");
                 if (w.empty()) wrong(key, n, "a path", "a non-empty path (leave model.table out for the shipped table)");
                 s.table = scene_path(s.origin[key], w);
             }},
            {"model", "average",
             [](Scene& s, auto& key, auto& n) {
                 const auto w = word(key, n, "\"first-order\" or \"full\"");
                 if (w == "first-order") s.average = Scene::Average::FirstOrder;
                 else if (w == "full") s.average = Scene::Average::Full;
                 else wrong(key, n, "one of the closures", "\"first-order\" (2.36)-(2.39), \"full\" (2.32)");
             }},
            {"model", "full_table",
             [](Scene& s, auto& key, auto& n) {
                 const auto w = word(key, n, "a path to a full-average table");
                 if (w.empty()) wrong(key, n, "a path", "a non-empty path (leave model.full_table out for the shipped table)");
                 s.full_table = scene_path(s.origin[key], w);
             }},
            {"model", "beta",
             [](Scene& s, auto& key, auto& n) {
                 const auto v = number_or_kinetic(key, n, "(2.52)");
                 s.model.beta_mode = v ? ModelOptions::Beta::Constant : ModelOptions::Beta::Kinetic;
                 if (v) s.model.beta = *v;
             }},
            {"model", "conductivity_ratio",
             [](Scene& s, auto& key, auto& n) {
                 const auto v = number_or_kinetic(key, n, "(2.53)");
                 s.model.conductivity_mode = v ? ModelOptions::Conductivity::Constant : ModelOptions::Conductivity::Kinetic;
                 if (v) s.model.kappa = *v;
             }},
            {"model", "radial_distribution",
             [](Scene& s, auto& key, auto& n) {
                 const auto w = word(key, n, "\"savage\" (2.46) or \"jenkins\" (2.45)");
                 if (w == "savage") s.model.radial = ModelOptions::Radial::Savage;
                 else if (w == "jenkins") s.model.radial = ModelOptions::Radial::Jenkins;
                 else wrong(key, n, "one of the radial distributions", "\"savage\" (2.46), \"jenkins\" (2.45)");
             }},
            {"shear", "nu", [](Scene& s, auto& key, auto& n) { s.shear.nu = number(key, n, "[nu0, nu_inf)"); }},
            {"shear", "shear_rate", [](Scene& s, auto& key, auto& n) { s.shear.shear_rate = number(key, n, "[1e-9, 1e8] 1/s"); }},
            {"shear", "restitution", [](Scene& s, auto& key, auto& n) { s.shear.restitution = number(key, n, "(0, 1]"); }},
            {"shear", "sweep_nu", [](Scene& s, auto& key, auto& n) { s.shear.sweep_nu = sweep(key, n, "nu in [nu0, nu_inf), 2 to 10000 points"); }},
            {"shear", "sweep_shear_rate",
             [](Scene& s, auto& key, auto& n) {
                 s.shear.sweep_shear_rate = sweep(key, n, "rates in [1e-9, 1e8] 1/s, 2 to 10000 points");
             }},
            {"shear", "compare_phi_deg",
             [](Scene& s, auto& key, auto& n) { s.shear.compare_phi_deg = numbers(key, n, "angles in [0.01, 90] deg"); }},
            {"shear", "compare_restitution",
             [](Scene& s, auto& key, auto& n) { s.shear.compare_restitution = numbers(key, n, "values in (0, 1]"); }},
        };
        for (Key& c : chute_keys()) v.push_back(std::move(c));
        return v;
    }();
    return k;
}

std::string known_keys(const std::string& section) {
    std::string out;
    for (const auto& k : keys())
        if (section == k.section) out += (out.empty() ? "" : ", ") + std::string(k.name);
    return out;
}

// origin: "scene 'file'" or "--set key=value", the start of every message about this key.
void set_key(Scene& s, const std::string& section, const std::string& name, const toml::node& value,
             const std::string& origin) {
    for (const auto& k : keys())
        if (section == k.section && name == k.name) {
            const std::string key = section + "." + name;
            s.origin[key] = origin;
            try {
                k.set(s, key, value);
            } catch (Error& e) {
                e.add_context(origin);
                throw;
            }
            return;
        }
    const std::string known = known_keys(section);
    if (known.empty())
        throw Error(concat(origin, ": unknown section [", section, "]; the sections are [material], [model], [shear], [chute]"),
                    Error::Kind::BadInput);
    throw Error(concat(origin, ": unknown key '", section, ".", name, "'; the keys of [", section, "] are: ", known),
                Error::Kind::BadInput);
}

// toml++ reads 1e-400 as 0 without a word (it refuses 1e400 itself). A zero or subnormal float is
// checked against its literal in the text: one that underflows a double is a BadInput, so the
// value typed, not the 0 it became, is what the message shows.
void check_floats(const toml::node& n, const std::string& key, const std::string& text) {
    if (auto t = n.as_table()) {
        for (const auto& [k, v] : *t) check_floats(v, key.empty() ? std::string(k.str()) : key + "." + std::string(k.str()), text);
    } else if (auto a = n.as_array()) {
        for (const auto& v : *a) check_floats(v, key, text);
    } else if (auto f = n.as_floating_point()) {
        const double v = f->get();
        if (v == 0 ? false : std::fabs(v) >= std::numeric_limits<double>::min()) return;
        const auto& r = n.source();
        std::size_t at = 0;
        for (std::uint32_t line = 1; line < r.begin.line && at != std::string::npos; ++line) at = text.find('\n', at) + 1;
        if (at == std::string::npos || r.end.line != r.begin.line) return;
        std::string literal = text.substr(at + r.begin.column - 1, r.end.column - r.begin.column);
        std::erase(literal, '_');
        errno = 0;
        std::strtod(literal.c_str(), nullptr);
        if (errno == ERANGE)
            throw BadInput(key, literal, "a number a double can hold (magnitude 0 or at least 2.2e-308)", {},
                           "underflows a double");
    }
}

void apply_table(Scene& s, const toml::table& root, const std::string& where) {
    for (const auto& [section, node] : root) {
        const std::string sec(section.str());
        auto t = node.as_table();
        if (!t)
            throw Error(concat("scene '", where, "': '", sec, "' must be a section ([", sec, "]), not a value"),
                        Error::Kind::BadInput);
        for (const auto& [key, value] : *t) set_key(s, sec, std::string(key.str()), value, "scene '" + where + "'");
    }
}

void apply_override(Scene& s, const std::string& o, const std::string& via = "--set") {
    const auto eq = o.find('='), dot = o.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq)
        throw Error(concat("--set '", o, "' must be section.key=value, for example --set shear.nu=0.85"),
                    Error::Kind::BadInput);
    const std::string section = o.substr(0, dot), name = o.substr(dot + 1, eq - dot - 1), value = o.substr(eq + 1);
    // Exactly one TOML value (a number, an array, a quoted string), else a bare word as a string;
    // a newline would let "0.8\nx = 1" set more than the key named, so it is refused.
    if (value.find_first_of("\r\n") != std::string::npos || value.find('\0') != std::string::npos)
        throw Error(concat("--set '", section, ".", name, "=...': the value holds a line break or a NUL; a --set value is "
                           "one TOML value on one line"),
                    Error::Kind::BadInput);
    toml::table parsed;
    try {
        parsed = toml::parse("v = " + value);
    } catch (const toml::parse_error&) {
        parsed = toml::table{{"v", value}};
    }
    try {
        check_floats(parsed, "", "v = " + value);
    } catch (BadInput& e) {
        e.rename(section + "." + name);
        e.add_context(via + " " + o);
        throw;
    }
    if (parsed.size() != 1 || !parsed.contains("v"))
        throw Error(concat("--set '", o, "': the value must be exactly one TOML value"), Error::Kind::BadInput);
    set_key(s, section, name, *parsed.get("v"), via + " " + o);
}

[[noreturn]] void out_of_range(const Scene& s, const std::string& key, double v, const std::string& range) {
    BadInput e(key, v, range);
    e.add_context(s.where(key));
    throw e;
}

// The ranges each key has on its own; ranges that depend on other keys are the problem's.
void validate_intrinsic(const Scene& s) {
    try {
        validate(s.material);
        validate(s.model);
    } catch (BadInput& e) {
        e.add_context(s.where(e.key()));
        throw;
    }
    const auto& c = s.chute;
    if (!(c.half_width_d > 0 && c.half_width_d <= 1e5)) out_of_range(s, "chute.half_width_d", c.half_width_d, "(0, 1e5]");
    if (!(c.wall_friction_deg > 0 && c.wall_friction_deg < 90))
        out_of_range(s, "chute.wall_friction_deg", c.wall_friction_deg, "(0, 90) deg (and at most arctan(sin phi))");
    if (!(c.nu_wall > 0 && c.nu_wall < 1)) out_of_range(s, "chute.nu_wall", c.nu_wall, "(0, 1) (and (nu0, nu_center))");
    if (!(c.nu_center > 0 && c.nu_center < 1))
        out_of_range(s, "chute.nu_center", c.nu_center, "(0, 1) (and (nu_wall, nu_inf))");
    if (!(c.g > 0 && c.g <= 1e4)) out_of_range(s, "chute.g", c.g, "(0, 1e4] m/s^2");
    if (!(c.rel_tol >= 1e-12 && c.rel_tol <= 1e-2)) out_of_range(s, "chute.rel_tol", c.rel_tol, "[1e-12, 1e-2]");
    // The slip and flux keys, where set (their defaults are placeholders the cross-key checks refuse).
    auto set = [&](const char* key) { return s.origin.count(key) > 0; };
    if (set("chute.mass_flux") && !(c.mass_flux > 0 && c.mass_flux <= 1e9))
        out_of_range(s, "chute.mass_flux", c.mass_flux, "(0, 1e9] kg/(m s)");
    if (set("chute.slip_velocity") && !(c.slip.velocity >= 0 && c.slip.velocity <= 1e6))
        out_of_range(s, "chute.slip_velocity", c.slip.velocity, "[0, 1e6] m/s");
    if (set("chute.slip_length_d") && !(c.slip.length_d >= 0 && c.slip.length_d <= 1e6))
        out_of_range(s, "chute.slip_length_d", c.slip.length_d, "[0, 1e6]");
    if (set("chute.specularity") && !(c.slip.specularity > 0 && c.slip.specularity <= 1))
        out_of_range(s, "chute.specularity", c.slip.specularity, "(0, 1]");
    if (set("chute.wall_restitution") && !(c.slip.restitution >= 0 && c.slip.restitution <= 1))
        out_of_range(s, "chute.wall_restitution", c.slip.restitution, "[0, 1]");
}

}  // namespace

std::vector<double> Sweep::values(bool logarithmic) const {
    std::vector<double> v;
    for (int i = 0; i < points; ++i) {
        const double f = points == 1 ? 0.0 : static_cast<double>(i) / (points - 1);
        v.push_back(logarithmic ? min * std::pow(max / min, f) : min + f * (max - min));
    }
    if (points > 1) v.back() = max;
    return v;
}

Scene parse_scene(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
    Scene s;
    s.source = source;
    toml::table root;
    try {
        root = toml::parse(text, source);
    } catch (const toml::parse_error& e) {
        std::ostringstream os;
        os << e.description() << " (line " << e.source().begin.line << ", column " << e.source().begin.column << ")";
        throw Error(concat("scene '", source, "' is not valid TOML: ", os.str()), Error::Kind::BadInput);
    }
    try {
        check_floats(root, "", text);
    } catch (BadInput& e) {
        e.add_context("scene '" + source + "'");
        throw;
    }
    apply_table(s, root, source);
    for (const auto& o : overrides) apply_override(s, o);
    s.overrides = overrides;
    validate_intrinsic(s);
    return s;
}

void apply_overrides(Scene& s, const std::vector<std::string>& overrides, const std::string& via) {
    for (const auto& o : overrides) apply_override(s, o, via);
    s.overrides.insert(s.overrides.end(), overrides.begin(), overrides.end());
    validate_intrinsic(s);
}

CoefficientSource TableCache::coefficients(const std::string& path, unsigned quantities) {
    const std::string abs = std::filesystem::absolute(find_table(path)).lexically_normal().string();
    const std::string key = file_version(abs);
    std::lock_guard lock(m_);
    auto it = coefficients_.find({key, quantities});
    if (it == coefficients_.end()) it = coefficients_.emplace(std::pair{key, quantities}, CoefficientSource::table(abs, quantities)).first;
    return it->second;
}

FullAverageTable::Slice TableCache::full_average(const std::string& path, double phi_deg) {
    const std::string abs = std::filesystem::absolute(find_full_table(path)).lexically_normal().string();
    const std::string key = file_version(abs);
    std::lock_guard lock(m_);
    auto s = slices_.find({key, phi_deg});
    if (s != slices_.end()) return s->second;
    auto t = full_.find(key);
    if (t == full_.end()) t = full_.emplace(key, FullAverageTable::load(abs)).first;
    // A slice is ~0.4 MB: a sweep over many friction angles keeps the last few hundred at most.
    if (slices_.size() >= kMaxSlices) slices_.clear();
    return slices_.emplace(std::pair{key, phi_deg}, t->second.slice(phi_deg)).first->second;
}

std::string Scene::where(const std::string& key) const {
    const auto it = origin.find(key);
    return it != origin.end() ? it->second : "scene '" + source + "'";
}

std::string read_scene_file(const std::string& path) {
    std::error_code ec;
    const std::string allowed = "a scene file (TOML, docs/scenes.md)";
    if (path.empty()) throw BadInput("scene", "''", allowed, {}, "is an empty path");
    if (std::filesystem::is_directory(path, ec)) throw BadInput("scene", "'" + path + "'", allowed, {}, "is a folder");
    if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
        throw BadInput("scene", "'" + path + "'", allowed, {}, "is not a regular file");
    constexpr std::uintmax_t kMaxBytes = 1 << 20;  // a scene is a few hundred bytes
    std::ifstream in(path, std::ios::binary);
    if (!in) throw BadInput("scene", "'" + path + "'", allowed, {}, "cannot be read (missing or unreadable)");
    std::string text;
    char buf[4096];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
        text.append(buf, static_cast<std::size_t>(in.gcount()));
        if (text.size() > kMaxBytes) throw BadInput("scene", "'" + path + "'", allowed + ", at most 1 MiB", {}, "is too large");
    }
    return text;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
    return parse_scene(read_scene_file(path), path, overrides);
}

CoefficientSource scene_source(const Scene& s, unsigned quantities) {
    if (s.coefficients == CoefficientSource::Kind::Exact) return CoefficientSource::exact();
    try {
        return s.tables ? s.tables->coefficients(s.table, quantities) : CoefficientSource::table(s.table, quantities);
    } catch (Error& e) {
        e.add_context(s.table.empty() ? std::string("the shipped coefficient table (model.table not set)")
                                      : concat(s.where("model.table"), ": model.table = '", s.table, "'"));
        throw;
    }
}

FullAverageTable::Slice scene_full_average(const Scene& s) {
    try {
        if (s.tables) return s.tables->full_average(s.full_table, s.material.phi_deg);
        return FullAverageTable::load(s.full_table).slice(s.material.phi_deg);
    } catch (Error& e) {
        e.add_context(s.full_table.empty() ? std::string("the shipped full-average table (model.full_table not set)")
                                           : concat(s.where("model.full_table"), ": model.full_table = '", s.full_table, "'"));
        throw;
    }
}

ShearClosure scene_shear_closure(const Scene& s, double A, double D) {
    if (s.average == Scene::Average::FirstOrder) return ShearClosure::first_order(A, D);
    return ShearClosure::full(scene_full_average(s), A, D);
}

std::vector<std::string> scene_keys() {
    std::vector<std::string> out;
    for (const auto& k : keys()) out.push_back(std::string(k.section) + "." + k.name);
    return out;
}

}  // namespace granflow::solvers
