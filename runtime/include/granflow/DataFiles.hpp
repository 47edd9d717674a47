#pragma once
// Where the shipped tables are, found when the program runs (no compile-time path in any public
// header, so an installed granflow and a build tree behave alike).
#include <string>
#include <vector>

namespace granflow {

/// The places searched for a shipped table, in order: `explicit_path` if not empty, else the
/// environment variable `env` if set and not empty (either is the only place then, returned as
/// given even if missing: the loader says so); else the installed data directory
/// (CMAKE_INSTALL_PREFIX/share/granflow as configured: docs/cpp.md) and the source tree the
/// library was built from (tables/).
std::vector<std::string> table_search_path(const std::string& file, const char* env, const std::string& explicit_path = {});

/// The first of table_search_path that exists. A BadTable naming every place tried when none
/// does.
std::string find_data_file(const std::string& file, const char* env, const std::string& explicit_path = {});

/// The coefficient table (savage1998.h5; environment variable GRANFLOW_TABLE).
std::string find_table(const std::string& explicit_path = {});

/// The full-average table of issue 13 (full-average.h5; environment variable GRANFLOW_FULL_TABLE).
std::string find_full_table(const std::string& explicit_path = {});

}  // namespace granflow
