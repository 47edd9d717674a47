#pragma once
// The problems granflow solves from a scene, in one table (Problems.cpp). Adding a problem is its
// folder under problems/ (its equations and solver), its run_<name>(Scene) in app/, and one row
// here: sweeps (--problem, the case dispatch, the tables loaded up front) and the checks of which
// scene belongs to which problem read the table, not string comparisons.
#include <nlohmann/json.hpp>

#include <span>
#include <string>
#include <string_view>

#include "granflow/app/Scene.hpp"

namespace granflow::solvers {

struct ProblemEntry {
    std::string_view name;        ///< "shear", "chute", "coefficients": --problem, the record's section
    std::string_view section;     ///< the scene section of its keys, [chute]; empty: none of its own
    std::string_view scene_kind;  ///< how a message names its scenes: "simple-shear", "chute"
    unsigned quantities;          ///< the coefficient-table quantities it reads (CoefficientSource.hpp)
    bool full_average;            ///< model.average = "full" loads the full-average table for it
    /// One sweep case: the scene solved and verified, its summary (as summary.json has it, without
    /// the record).
    nlohmann::ordered_json (*sweep_case)(const Scene&);
};

/// Every problem, in the order messages list them.
std::span<const ProblemEntry> problems();

/// The problem called `name`; a BadInput of `key` (e.g. "--problem") naming the allowed ones
/// otherwise, `quoted` ("\"chute\", ...") or bare ("chute, ..."), with `why` as its reason.
const ProblemEntry& find_problem(const std::string& name, const std::string& key, bool quoted = false,
                                 const std::string& why = {});

/// The names, joined with ", " (`last` before the last one), each in double quotes if `quoted`.
std::string problem_names(bool quoted = false, const char* last = ", ");

/// The problem whose scene section `s` sets keys of, if exactly one does (sections of no
/// problem, and problems with no section, do not count); nullptr otherwise.
const ProblemEntry* problem_of_scene(const Scene& s);

}  // namespace granflow::solvers
