#include "granflow/app/Scene.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <filesystem>
#include <functional>
#include <map>
#include <regex>
#include <charconv>
#include <cstdio>
#include <sstream>
#include <toml++/toml.h>

#include "granflow/io/DataFiles.hpp"
#include "granflow/base/Error.hpp"
#include "granflow/app/Record.hpp"
#include "granflow/model/FrictionAngle.hpp"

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
        {"chute", "g", [](Scene& s, auto& key, auto& n) { s.chute.g = number(key, n, "(0, 1e4] m/s^2"); }},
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

const std::vector<Key>& keys() {  // declarative table: one row per scene key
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

// TOML text as toml++ parsed it. toml++ refuses a number literal that TOML's types cannot hold:
// an integer beyond 64 bits (99999999999999999999) or a float beyond a double (1e400). That is a
// number out of range, not a malformed value: such a literal is put back as the float it is (or as
// +-inf, 0 beyond a double), and `typed` keeps the literal at its (line, column) for the messages.
struct Toml {
    toml::table root;
    std::string text;
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::string> typed;
};

// The offset of a 1-based (line, column) in `text`, or npos.
std::size_t offset_of(const std::string& text, std::uint32_t line, std::uint32_t column) {
    std::size_t at = 0;
    for (std::uint32_t l = 1; l < line && at != std::string::npos; ++l) {
        at = text.find('\n', at);
        if (at != std::string::npos) ++at;
    }
    return at == std::string::npos || at + column - 1 > text.size() ? std::string::npos : at + column - 1;
}

// Puts the decimal number literal that ends (or starts) at the parse error `at` back in a form
// toml++ takes; false if there is none there.
bool widen_number(Toml& t, std::uint32_t line, std::size_t at) {
    static const std::regex decimal(R"([+-]?[0-9][0-9_]*(\.[0-9][0-9_]*)?([eE][+-]?[0-9][0-9_]*)?)");
    auto part = [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '+' || c == '-';
    };
    std::size_t b = at, e = at;
    while (b > 0 && t.text[b - 1] != '\n' && part(t.text[b - 1])) --b;
    while (e < t.text.size() && part(t.text[e])) ++e;
    std::string literal = t.text.substr(b, e - b);
    if (literal.empty() || !std::regex_match(literal, decimal)) return false;
    std::string digits = literal;
    std::erase(digits, '_');
    errno = 0;
    const double v = std::strtod(digits.c_str(), nullptr);
    const bool range = errno == ERANGE;
    long long i = 0;
    const char* first = digits.c_str() + (digits[0] == '+');
    const bool fits = digits.find_first_of(".eE") == std::string::npos
                          ? std::from_chars(first, digits.c_str() + digits.size(), i).ec == std::errc{}
                          : !range;
    if (fits && literal.size() <= 126) return false;  // a number toml++ takes: the error is another
    char buf[40] = "0.0";
    if (!range) *std::to_chars(buf, buf + sizeof buf - 1, v, std::chars_format::scientific).ptr = '\0';
    else if (std::fabs(v) > 1) std::snprintf(buf, sizeof buf, "%s", v < 0 ? "-inf" : "inf");
    const std::size_t nl = b == 0 ? std::string::npos : t.text.rfind('\n', b - 1);
    const auto column = static_cast<std::uint32_t>(b - (nl == std::string::npos ? 0 : nl + 1) + 1);
    if (range) t.typed[{line, column}] = literal;
    t.text.replace(b, e - b, buf);
    return true;
}

Toml parse_toml(const std::string& text, const std::string& source) {
    Toml t{{}, text, {}};
    for (int tries = 0;; ++tries) {
        try {
            t.root = toml::parse(t.text, source);
            return t;
        } catch (const toml::parse_error& e) {
            const auto& r = e.source().begin;
            const std::size_t at = offset_of(t.text, r.line, r.column);
            if (tries >= 64 || at == std::string::npos || !widen_number(t, r.line, at)) throw;
        }
    }
}

// A float beyond a double's range is a BadInput showing the literal typed, not the 0 or inf it
// became: toml++ reads 1e-400 as 0 without a word, and parse_toml puts 1e400 back as inf. A zero
// or subnormal float is checked against its literal in the text.
void check_floats(const toml::node& n, const std::string& key, const Toml& t) {
    if (auto tab = n.as_table()) {
        for (const auto& [k, v] : *tab)
            check_floats(v, key.empty() ? std::string(k.str()) : key + "." + std::string(k.str()), t);
    } else if (auto a = n.as_array()) {
        for (const auto& v : *a) check_floats(v, key, t);
    } else if (auto f = n.as_floating_point()) {
        const double v = f->get();
        const auto& r = n.source();
        if (const auto it = t.typed.find({r.begin.line, r.begin.column}); it != t.typed.end()) {
            if (std::isinf(v))
                throw BadInput(key, it->second, "a number a double can hold (magnitude at most 1.8e308)", {},
                               "overflows a double");
            throw BadInput(key, it->second, "a number a double can hold (magnitude 0 or at least 2.2e-308)", {},
                           "underflows a double");
        }
        if (v == 0 ? false : std::fabs(v) >= std::numeric_limits<double>::min()) return;
        const std::size_t at = offset_of(t.text, r.begin.line, r.begin.column);
        if (at == std::string::npos || r.end.line != r.begin.line) return;
        std::string literal = t.text.substr(at, r.end.column - r.begin.column);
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
    Toml parsed;
    try {
        parsed = parse_toml("v = " + value, "--set");
    } catch (const toml::parse_error&) {
        parsed.root = toml::table{{"v", value}};
    }
    try {
        check_floats(parsed.root, "", parsed);
    } catch (BadInput& e) {
        e.rename(section + "." + name);
        e.add_context(via + " " + o);
        throw;
    }
    if (parsed.root.size() != 1 || !parsed.root.contains("v"))
        throw Error(concat("--set '", o, "': the value must be exactly one TOML value"), Error::Kind::BadInput);
    set_key(s, section, name, *parsed.root.get("v"), via + " " + o);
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
    Toml parsed;
    try {
        parsed = parse_toml(text, source);
    } catch (const toml::parse_error& e) {
        std::ostringstream os;
        os << e.description() << " (line " << e.source().begin.line << ", column " << e.source().begin.column << ")";
        throw Error(concat("scene '", source, "' is not valid TOML: ", os.str()), Error::Kind::BadInput);
    }
    try {
        check_floats(parsed.root, "", parsed);
    } catch (BadInput& e) {
        e.add_context("scene '" + source + "'");
        throw;
    }
    apply_table(s, parsed.root, source);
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

const FullAverageTable& TableCache::full_table(const std::string& path) {
    const std::string abs = std::filesystem::absolute(find_full_table(path)).lexically_normal().string();
    const std::string key = file_version(abs);
    std::lock_guard lock(m_);
    auto t = full_.find(key);
    if (t == full_.end()) t = full_.emplace(key, FullAverageTable::load(abs)).first;
    return t->second;
}

std::string Scene::where(const std::string& key) const {
    const auto it = origin.find(key);
    return it != origin.end() ? it->second : "scene '" + source + "'";
}

namespace {

// The text of an open scene file, at most kMaxBytes; every read error is an error (EIO from
// /proc/self/mem must not read as an empty scene).
std::string read_all(int fd, const std::string& path, const std::string& allowed) {
    constexpr std::size_t kMaxBytes = 1 << 20;  // a scene is a few hundred bytes
    std::string text;
    char buf[4096];
    for (;;) {
        const ssize_t n = ::read(fd, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0)
            throw BadInput("scene", "'" + path + "'", allowed, {},
                           concat("cannot be read (", std::strerror(errno), ")"));
        if (n == 0) return text;
        text.append(buf, static_cast<std::size_t>(n));
        if (text.size() > kMaxBytes) throw BadInput("scene", "'" + path + "'", allowed + ", at most 1 MiB", {}, "is too large");
    }
}

}  // namespace

std::string read_scene_file(const std::string& path) {
    const std::string allowed = "a scene file (TOML, docs/scenes.md)";
    auto refuse = [&](const std::string& problem) { return BadInput("scene", "'" + path + "'", allowed, {}, problem); };
    if (path.empty()) throw BadInput("scene", "''", allowed, {}, "is an empty path");
    // A device or a FIFO is not even opened (an open can have effects); the open file is checked
    // again, so what is read is what was checked. O_NONBLOCK: a FIFO's open never waits for a writer.
    auto kind = [&](const struct stat& st) {
        if (S_ISDIR(st.st_mode)) throw refuse("is a folder");
        if (!S_ISREG(st.st_mode)) throw refuse("is not a regular file (a device, a FIFO or a socket)");
    };
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) kind(st);
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) throw refuse(concat("cannot be read (", std::strerror(errno), ")"));
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    if (::fstat(fd, &st) != 0) throw refuse(concat("cannot be read (", std::strerror(errno), ")"));
    kind(st);
    std::string text = read_all(fd, path, allowed);
    // A file with nothing in it is a scene that was never written (a failed copy, `> file`), not a
    // request for the defaults: those are asked for with a comment, which is TOML's empty document.
    if (text.find_first_not_of(" \t\r\n") == std::string::npos)
        throw refuse(concat(text.empty() ? "is empty (zero bytes)" : "holds only white space",
                            "; to run every key at its default on purpose, give a scene with a comment only, such as "
                            "'# every key at its default'"));
    return text;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
    return parse_scene(read_scene_file(path), path, overrides);
}

void check_scene_problem(const Scene& s, const std::string& problem) {
    const std::string other = problem == "chute" ? "shear" : "chute";
    std::string mine, theirs;  // the first key of each section the scene sets
    for (const auto& [key, from] : s.origin) {
        if (mine.empty() && key.rfind(problem + ".", 0) == 0) mine = key;
        if (theirs.empty() && key.rfind(other + ".", 0) == 0) theirs = key;
    }
    if (!mine.empty() || theirs.empty()) return;
    throw BadInput("scene", "'" + s.source + "'", concat("a scene with a [", problem, "] section (docs/scenes.md)"),
                   concat("run granflow ", other, " --scene ", s.source, ", or give it a [", problem, "] section"),
                   concat("has no [", problem, "] section: it is a ", other == "shear" ? "simple-shear" : "chute",
                          " scene (it sets ", theirs, ")"));
}

namespace {

// Where a table came from, added to an error from loading it: a path that names no table file
// (the library's BadInput "table") becomes a BadInput of the scene key, once.
void name_table_key(Error& e, const Scene& s, const char* key, const std::string& path, const char* shipped) {
    auto* bad = dynamic_cast<BadInput*>(&e);
    if (bad && bad->key() == "table" && !path.empty()) {
        bad->rename(key);
        e.add_context(s.where(key));
        return;
    }
    e.add_context(path.empty() ? std::string(shipped) : concat(s.where(key), ": ", key, " = '", path, "'"));
}

}  // namespace

CoefficientSource scene_source(const Scene& s, unsigned quantities) {
    if (s.coefficients == CoefficientSource::Kind::Exact) return CoefficientSource::exact();
    try {
        return s.tables ? s.tables->coefficients(s.table, quantities) : CoefficientSource::table(s.table, quantities);
    } catch (Error& e) {
        name_table_key(e, s, "model.table", s.table, "the shipped coefficient table (model.table not set)");
        throw;
    }
}

FullAverageTable::Slice scene_full_average(const Scene& s) {
    try {
        if (s.tables) return s.tables->full_average(s.full_table, s.material.phi_deg);
        return FullAverageTable::load(s.full_table).slice(s.material.phi_deg);
    } catch (Error& e) {
        name_table_key(e, s, "model.full_table", s.full_table, "the shipped full-average table (model.full_table not set)");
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
