#include "granflow/app/SweepFiles.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "granflow/base/Error.hpp"
#include "granflow/io/Hdf5File.hpp"
#include "granflow/io/TableReader.hpp"
#include "granflow/app/Writers.hpp"

namespace granflow::solvers {

namespace {

std::string csv_field(const std::string& s) {
    if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

nlohmann::ordered_json axes_json(const std::vector<SweepAxis>& axes) {
    auto j = nlohmann::ordered_json::array();
    for (const auto& a : axes) j.push_back({{"key", a.key}, {"values", a.values}});
    return j;
}

// The axes back from their JSON; the numbers as parse_vary finds them.
std::vector<SweepAxis> axes_from(const std::string& text) {
    std::vector<SweepAxis> out;
    for (const auto& a : nlohmann::json::parse(text)) {
        SweepAxis ax{a.at("key").get<std::string>(), a.at("values").get<std::vector<std::string>>(), {}};
        if (ax.values.empty()) throw Error("an axis has no values");
        ax.numbers = numbers_of(ax.values);
        out.push_back(std::move(ax));
    }
    return out;
}

// The columns a file declares, checked: [name, "number"|"text"] pairs, names unique, at most
// kMaxColumns, "case" first and then the axes, status, error_kind and error.
constexpr std::size_t kMaxColumns = 100000;
std::vector<std::pair<std::string, bool>> declared_columns(const std::string& text) {
    const auto j = nlohmann::json::parse(text);
    if (!j.is_array() || j.size() > kMaxColumns) throw Error("'sweep.columns' is not a list of at most 1e5 columns");
    std::vector<std::pair<std::string, bool>> out;
    std::map<std::string, int> seen;
    for (const auto& c : j) {
        const std::string name = c.at(0).get<std::string>(), type = c.at(1).get<std::string>();
        if (type != "text" && type != "number") throw Error(concat("column '", name, "' has type '", type, "'"));
        if (seen[name]++) throw Error(concat("column '", name, "' is declared twice"));
        out.emplace_back(name, type == "text");
    }
    for (const char* need : {"case", "status", "error_kind", "error"})
        if (!seen.count(need)) throw Error(concat("column '", need, "' is not declared"));
    return out;
}

// declared_columns inside the reads: what the JSON library throws becomes the Error a reading
// child made of it (its text), so a file reads to the same message in this process or a child.
std::vector<std::pair<std::string, bool>> columns_read(const std::string& text) {
    try {
        return declared_columns(text);
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(e.what());
    }
}

// The reads of read_sweep (read_table: here, or recorded in a child and replayed): the attributes
// and every column, as bytes. Every length is checked before its data is read, so a damaged count
// costs no memory. The same calls given the same answers, as read_table requires.
std::string read_raw(const TableReader& f) {
    ByteWriter w;
    for (const char* a : {"sweep.problem", "sweep.fingerprint", "sweep.axes", "sweep.columns", "record_json"})
        w.put(f.attribute_string(a));
    const std::int64_t cases = f.attribute_int("sweep.cases");
    if (cases < 1 || cases > kMaxSweepCases)
        throw Error(concat("it claims ", cases, " cases, outside [1, ", kMaxSweepCases, "]"));
    for (const char* a : {"sweep.cases", "sweep.shard", "sweep.shards"}) w.put(f.attribute_int(a));
    const auto n = f.shape("case");
    if (n.size() != 1 || n[0] > static_cast<std::size_t>(cases))
        throw Error(concat("dataset 'case' is not one list of at most ", cases, " rows"));
    w.put(std::span<const std::int64_t>(f.read_int("case")));
    for (const auto& [name, text] : columns_read(f.attribute_string("sweep.columns"))) {
        if (name == "case") continue;  // read first, as integers
        if (f.shape(name) != n) throw Error(concat("column '", name, "' is not as long as 'case' (", n[0], " rows)"));
        if (text) {
            const auto v = f.read_strings(name);
            w.put(static_cast<std::int64_t>(v.size()));
            for (const auto& x : v) w.put(x);
        } else {
            w.put(std::span<const double>(f.read_double(name)));
        }
    }
    return w.bytes();
}

// Rows from the columns read; every column as long as "case". The varied keys' columns are
// skipped by name: their values come from the axes.
std::vector<SweepRow> rows_from(ByteReader& r, const std::vector<std::pair<std::string, bool>>& columns,
                                const std::vector<std::int64_t>& index, const std::vector<SweepAxis>& axes) {
    std::vector<SweepRow> rows(index.size());
    for (std::size_t i = 0; i < rows.size(); ++i) rows[i].index = index[i];
    for (const auto& column : columns) {
        const std::string& name = column.first;  // not a structured binding: clang 14 cannot capture one
        const bool text = column.second;
        if (name == "case") continue;
        std::vector<std::string> t;
        std::vector<double> x;
        if (text) {
            const std::int64_t n = r.get_int();
            if (n != static_cast<std::int64_t>(rows.size())) throw Error(concat("column '", name, "' has ", n, " rows"));
            for (std::int64_t j = 0; j < n; ++j) t.push_back(r.get_string());
        } else {
            x = r.get_doubles();
            if (x.size() != rows.size()) throw Error(concat("column '", name, "' has ", x.size(), " rows"));
        }
        if (std::any_of(axes.begin(), axes.end(), [&](const SweepAxis& a) { return a.key == name; })) continue;
        for (std::size_t i = 0; i < rows.size(); ++i) {
            auto& row = rows[i];
            if (name == "status") row.status = t[i];
            else if (name == "error_kind") row.error_kind = t[i];
            else if (name == "error") row.error = t[i];
            else if (text && !t[i].empty()) row.values[name] = t[i];
            else if (!text && !std::isnan(x[i])) row.values[name] = x[i];
        }
    }
    return rows;
}

// The checks of a file read: its cases in range, in its shard, once each; a known status.
void check_rows(const SweepFile& f) {
    std::vector<char> seen(static_cast<std::size_t>(f.cases), 0);
    for (const auto& row : f.rows) {
        if (row.index < 0 || row.index >= f.cases || !f.shard.has(static_cast<std::size_t>(row.index)))
            throw Error(concat("case ", row.index, " is outside its shard ", f.shard.shard, "/", f.shard.shards, " of ",
                               f.cases, " cases"));
        if (seen[static_cast<std::size_t>(row.index)]++) throw Error(concat("case ", row.index, " is there twice"));
        if (row.status != "ok" && row.status != "failed")
            throw Error(concat("case ", row.index, " has status '", row.status, "', not ok or failed"));
    }
}

// The two refusals of Hdf5File::open_read, in its words and before read_table's own checks of the
// path, so that a sweep file that is missing, not a file or not HDF5 is refused as it always was.
// A sweep.h5 has no checksum block: its HDF5 signature is at byte 0.
void check_sweep_path(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw BadTable(path, "does not exist or is not a regular file");
    char head[8] = {};
    std::ifstream in(path, std::ios::binary);
    in.read(head, sizeof head);
    if (in.gcount() != sizeof head || std::memcmp(head, "\x89HDF\r\n\x1a\n", sizeof head) != 0)
        throw BadTable(path, "not an HDF5 file (no HDF5 signature: wrong format or corrupted)");
}

// A BadInput of `key` (the input it is about) whose message is `text`, worded as it was before
// these refusals had a key: the CLI and docs/sweeps.md quote it.
class SweepInputError final : public BadInput {
public:
    SweepInputError(std::string key, std::string value, std::string allowed, const std::string& text)
        : BadInput(std::move(key), std::move(value), std::move(allowed)) {
        set_body(text);
    }
};

}  // namespace

SweepFile sweep_header(const SweepPlan& plan, const Shard& shard) {
    SweepFile h;
    h.problem = plan.problem;
    h.fingerprint = plan.fingerprint;
    h.cases = static_cast<std::int64_t>(plan.size());
    h.shard = shard;
    h.axes = plan.axes;
    h.record_json = to_json(plan.record).dump();
    return h;
}

std::string sweep_csv(const std::vector<SweepColumn>& columns) {
    std::ostringstream csv;
    for (std::size_t c = 0; c < columns.size(); ++c) csv << (c ? "," : "") << csv_field(columns[c].name);
    csv << "\n";
    const std::size_t n = columns.empty() ? 0 : std::max(columns[0].numbers.size(), columns[0].texts.size());
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t c = 0; c < columns.size(); ++c) {
            if (c) csv << ",";
            if (columns[c].text) csv << csv_field(columns[c].texts[i]);
            else csv << (std::isnan(columns[c].numbers[i]) ? std::string("nan") : shortest_text(columns[c].numbers[i]));
        }
        csv << "\n";
    }
    return csv.str();
}

void write_sweep(OutputSet& out, const SweepFile& head, const std::vector<SweepRow>& rows, const std::string& prefix) {
    const auto columns = sweep_columns(head.axes, rows, head.columns);
    const std::size_t shard_cases = head.shard.count(static_cast<std::size_t>(head.cases));
    out.write_text(prefix + "sweep.csv", sweep_csv(columns));
    write_h5(out, prefix + "sweep.h5", [&](Hdf5File& f) {
        std::vector<std::int64_t> index;
        for (const auto& r : rows) index.push_back(r.index);
        f.write("case", index);
        auto names = nlohmann::ordered_json::array();
        for (const auto& c : columns) {
            names.push_back({c.name, c.text ? "text" : "number"});
            if (c.name == "case") continue;
            if (c.text) f.write(c.name, std::span<const std::string>(c.texts));
            else f.write(c.name, c.numbers);
        }
        f.set_attribute("sweep.problem", head.problem);
        f.set_attribute("sweep.fingerprint", head.fingerprint);
        f.set_attribute("sweep.cases", head.cases);
        f.set_attribute("sweep.shard", static_cast<std::int64_t>(head.shard.shard));
        f.set_attribute("sweep.shards", static_cast<std::int64_t>(head.shard.shards));
        f.set_attribute("sweep.rows", static_cast<std::int64_t>(rows.size()));
        f.set_attribute("sweep.complete", static_cast<std::int64_t>(rows.size() == shard_cases));
        f.set_attribute("sweep.axes", axes_json(head.axes).dump());
        f.set_attribute("sweep.columns", names.dump());
        write_record_attributes(f, nlohmann::ordered_json::parse(head.record_json));
    });
}

SweepFile read_sweep(const std::string& path, TableIsolation isolation, const std::string& key) {
    const auto refuse = [&](const std::string& text) {
        return SweepInputError(key, "'" + path + "'", "a sweep.h5 that granflow sweep or merge wrote", text);
    };
    SweepFile f;
    f.path = path;
    try {
        check_sweep_path(path);
        std::string bytes;
        read_table(path, isolation, [&](const TableReader& t) { bytes = read_raw(t); });
        ByteReader r(bytes);
        f.problem = r.get_string();
        f.fingerprint = r.get_string();
        f.axes = axes_from(r.get_string());
        f.columns = declared_columns(r.get_string());
        f.record_json = r.get_string();
        f.cases = r.get_int();
        const std::int64_t k = r.get_int(), n = r.get_int();
        if (!(n >= 1 && n <= kMaxShards && k >= 1 && k <= n))
            throw Error(concat("shard ", k, "/", n, " is not K/N with 1 <= K <= N <= 1e6"));
        f.shard = {static_cast<int>(k), static_cast<int>(n)};
        double product = 1;
        for (const auto& a : f.axes) product *= static_cast<double>(a.values.size());
        if (product != static_cast<double>(f.cases))
            throw Error(concat("it claims ", f.cases, " cases, its axes make ", product));
        const auto index = r.get_ints();
        f.rows = rows_from(r, f.columns, index, f.axes);
        check_rows(f);
        f.complete = f.rows.size() == f.shard.count(static_cast<std::size_t>(f.cases));
    } catch (const BadTable& e) {
        throw refuse(concat("sweep file '", path, "': ", e.problem()));
    } catch (const Error& e) {
        throw refuse(concat("sweep file '", path, "': ", e.what()));
    } catch (const std::exception& e) {  // JSON that does not parse or has the wrong shape
        throw refuse(concat("sweep file '", path, "' is not a granflow sweep file: ", e.what()));
    }
    return f;
}

namespace {

// Thrown under the commit lock: the folder holds a sweep.h5 that this run may not replace.
struct NotThisRunsFile {};

// A new, empty sibling of `dir`: DIR-2, DIR-3, ..., the first that does not exist. mkdir claims
// a name atomically, so two runs sent aside at once get two folders.
std::string new_sibling(const std::string& dir) {
    namespace fs = std::filesystem;
    std::string base = dir;
    while (base.size() > 1 && base.back() == '/') base.pop_back();
    if (const auto name = fs::path(base).filename(); name == "." || name == ".." || base == "/") {
        base = fs::absolute(base).lexically_normal().string();
        while (base.size() > 1 && base.back() == '/') base.pop_back();
    }
    for (int k = 2; k < 10000; ++k) {
        const std::string s = concat(base, "-", k);
        if (::mkdir(s.c_str(), 0755) == 0) return s;
        if (errno != EEXIST)
            throw OutputError(s, concat("cannot create it for this run's files, which another run's sweep.h5 in '",
                                        dir, "' keeps out of there: ", std::strerror(errno)));
    }
    throw OutputError(base + "-2", "it and the next 9997 sibling names are taken");
}

}  // namespace

SweepOutput::SweepOutput(std::string dir, FileVersion start, bool overwrite)
    : asked_(dir), dir_(std::move(dir)), last_(start), overwrite_(overwrite) {}

// One commit into dir_, refused (false, nothing moved) when its sweep.h5 is neither absent nor
// the version this run started from or wrote last.
bool SweepOutput::try_commit(const SweepFile& head, const std::vector<SweepRow>& rows) {
    const std::string file = (std::filesystem::path(dir_) / "sweep.h5").string();
    OutputSet files(dir_);
    write_sweep(files, head, rows);
    try {
        files.commit(
            [&] {
                const FileVersion now = version_of(file);
                if (now.exists && !overwrite_ && !(now == last_)) throw NotThisRunsFile{};
            },
            [&] { last_ = version_of(file); });
    } catch (const NotThisRunsFile&) {
        return false;
    }
    return true;
}

void SweepOutput::write(const SweepFile& head, const std::vector<SweepRow>& rows) {
    if (try_commit(head, rows)) return;
    for (;;) {  // another run's sweep.h5 is there: a new sibling, until one takes the files
        dir_ = new_sibling(asked_);
        last_ = {};
        try {
            if (try_commit(head, rows)) return;
        } catch (...) {
            ::rmdir(dir_.c_str());  // the empty folder claimed above, if nothing went in
            throw;
        }
    }
}

SweepFile merge_sweeps(const std::vector<SweepFile>& parts) {
    const char* allowed = "the sweep.h5 files of one sweep's shards, every case in exactly one";
    if (parts.empty())
        throw SweepInputError("merge inputs", "(none)", allowed, "merge needs at least one sweep folder");
    SweepFile m = parts.front();
    m.path.clear();
    m.shard = {1, 1};
    m.rows.clear();
    std::vector<const SweepFile*> owner(static_cast<std::size_t>(m.cases), nullptr);
    for (std::size_t k = 0; k < parts.size(); ++k) {
        const SweepFile& p = parts[k];
        const std::string key = concat("merge input ", k + 1), value = "'" + p.path + "'";
        for (const auto& c : p.columns)
            if (std::find(m.columns.begin(), m.columns.end(), c) == m.columns.end()) m.columns.push_back(c);
        if (p.fingerprint != m.fingerprint || p.cases != m.cases)
            throw SweepInputError(key, value, allowed,
                                  concat("'", p.path, "' is from another sweep than '", parts.front().path,
                                         "' (scene, --set, --vary or tables differ: fingerprints ",
                                         p.fingerprint.substr(0, 12), " and ", m.fingerprint.substr(0, 12), ")"));
        for (const auto& row : p.rows) {
            if (row.index < 0 || row.index >= m.cases)
                throw SweepInputError(key, value, allowed,
                                      concat("'", p.path, "' holds case ", row.index, ", outside [0, ", m.cases, ")"));
            auto& o = owner[static_cast<std::size_t>(row.index)];
            if (o)
                throw SweepInputError(key, value, allowed,
                                      concat("case ", row.index, " is in both '", o->path, "' and '", p.path, "'"));
            o = &p;
            m.rows.push_back(row);
        }
    }
    std::vector<std::int64_t> missing;
    for (std::size_t i = 0; i < owner.size(); ++i)
        if (!owner[i]) missing.push_back(static_cast<std::int64_t>(i));
    if (!missing.empty()) {
        std::string list;
        for (std::size_t i = 0; i < std::min<std::size_t>(missing.size(), 10); ++i) list += (i ? ", " : "") + std::to_string(missing[i]);
        throw SweepInputError("merge inputs", concat(parts.size(), " folders"), allowed,
                              concat(missing.size(), " of ", m.cases, " cases are in none of the folders (", list,
                                     missing.size() > 10 ? ", ..." : "",
                                     "); run the shards that hold them, or --resume the unfinished ones"));
    }
    std::sort(m.rows.begin(), m.rows.end(), [](const SweepRow& a, const SweepRow& b) { return a.index < b.index; });
    m.complete = true;
    return m;
}

}  // namespace granflow::solvers
