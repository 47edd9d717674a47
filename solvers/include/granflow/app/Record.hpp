#pragma once
// What was run: every output (summary.json, the HDF5 attributes) carries this record, so that a
// result can be traced and rerun — every resolved input value, the --set overrides as given, the
// coefficient source with the table's absolute path and SHA-256, the granflow version and the date.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "granflow/app/Scene.hpp"

namespace granflow::solvers {

struct RunRecord {
    std::string command;                 ///< "granflow chute", "granflow shear", ...
    std::string scene;                   ///< the scene file, absolute ("<text>" for a string)
    std::vector<std::string> overrides;  ///< the --set overrides, as given, in order
    nlohmann::ordered_json inputs;       ///< every resolved input: material, model, and the problem's section
    /// The lengths and the density in SI units, echoed (issue 25 §8: a d of 5 meant in mm shows as
    /// d_m = 5): d_m, rho_s_kg_m3, and for a chute half_width_m = b = (b/d) d. "inputs_si" in JSON.
    nlohmann::ordered_json inputs_si;
    std::string coefficients;            ///< "table" or "exact"
    std::string table, table_sha256;     ///< absolute path and checksum of the table (empty for exact)
    std::string full_table, full_table_sha256;  ///< the full-average table (model.average = "full" only)
    std::string version;                 ///< git describe of the build ("-dirty": uncommitted changes)
    bool dirty = false;
    std::string date_utc;                ///< ISO 8601, when the run started
};

/// The record of a run of `command` on scene `s`; `section` ("chute", "shear" or "") picks the
/// problem keys recorded beside [material] and [model]. Reads the table file once for its checksum.
RunRecord make_record(const Scene& s, const std::string& command, const std::string& section);

nlohmann::ordered_json to_json(const RunRecord& r);

/// SHA-256 of a file, as 64 hex digits; an Error names the file if it cannot be read.
std::string sha256_file(const std::string& path);
/// A file's identity for caches: "path|size|mtime", so that a file rewritten in place is another
/// version (a file that cannot be stat'ed: the path alone).
std::string file_version(const std::string& path);

/// SHA-256 of a string, as 64 hex digits.
std::string sha256_text(const std::string& text);

}  // namespace granflow::solvers
