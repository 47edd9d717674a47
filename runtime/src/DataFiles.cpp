#include "granflow/DataFiles.hpp"

#include <cstdlib>
#include <filesystem>

#include "granflow/Error.hpp"

// Private to this file, from runtime/CMakeLists.txt: the installed data directory and the
// source tree's tables/ [absolute paths].
#ifndef GRANFLOW_INSTALL_DATADIR
#error "GRANFLOW_INSTALL_DATADIR must be defined by the build"
#endif
#ifndef GRANFLOW_SOURCE_TABLES
#error "GRANFLOW_SOURCE_TABLES must be defined by the build"
#endif

namespace granflow {

std::vector<std::string> table_search_path(const std::string& file, const char* env, const std::string& explicit_path) {
    if (!explicit_path.empty()) return {explicit_path};
    // A set variable is as explicit as a path: a typo there must not fall through to another table.
    if (const char* v = env ? std::getenv(env) : nullptr; v && *v) return {v};
    std::vector<std::string> out;
    out.push_back((std::filesystem::path(GRANFLOW_INSTALL_DATADIR) / file).string());
    out.push_back((std::filesystem::path(GRANFLOW_SOURCE_TABLES) / file).string());
    return out;
}

std::string find_data_file(const std::string& file, const char* env, const std::string& explicit_path) {
    const std::vector<std::string> places = table_search_path(file, env, explicit_path);
    if (places.size() == 1) return places.front();  // explicit, or named by the variable: as given
    std::string tried;
    for (const std::string& p : places) {
        std::error_code ec;
        if (std::filesystem::is_regular_file(p, ec)) return p;
        tried += (tried.empty() ? "" : ", ") + p;
    }
    throw BadTable(file, concat("not found; tried ", tried, " (", env ? concat("$", env, " is not set; ") : "", "set ",
                                env ? env : "the path", " to the table, or install granflow: cmake --install)"));
}

std::string find_table(const std::string& explicit_path) {
    return find_data_file("savage1998.h5", "GRANFLOW_TABLE", explicit_path);
}

std::string find_full_table(const std::string& explicit_path) {
    return find_data_file("full-average.h5", "GRANFLOW_FULL_TABLE", explicit_path);
}

}  // namespace granflow
