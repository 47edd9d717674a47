#include "granflow/io/TableReader.hpp"

#include <atomic>
#include <map>
#include <type_traits>
#include <utility>

#include "granflow/base/Error.hpp"
#include "granflow/io/Hdf5File.hpp"
#include "granflow/io/TableFile.hpp"

namespace granflow {

namespace {

std::atomic<TableIsolation> g_default{TableIsolation::InProcess};

// ------------------------------------------------ the answers, as bytes (ByteWriter/ByteReader)

void put(ByteWriter& w, bool v) { w.put(std::int64_t{v}); }
void put(ByteWriter& w, std::int64_t v) { w.put(v); }
void put(ByteWriter& w, double v) { w.put(v); }
void put(ByteWriter& w, const std::string& v) { w.put(v); }
void put(ByteWriter& w, const std::vector<double>& v) { w.put(std::span<const double>(v)); }
void put(ByteWriter& w, const std::vector<std::int64_t>& v) { w.put(std::span<const std::int64_t>(v)); }
void put(ByteWriter& w, const std::vector<std::size_t>& v) {
    w.put(std::vector<std::int64_t>(v.begin(), v.end()));
}
void put(ByteWriter& w, const std::vector<std::string>& v) {
    w.put(static_cast<std::int64_t>(v.size()));
    for (const auto& s : v) w.put(s);
}

template <class T>
T get(ByteReader& r);
template <>
bool get<bool>(ByteReader& r) { return r.get_int() != 0; }
template <>
std::int64_t get<std::int64_t>(ByteReader& r) { return r.get_int(); }
template <>
double get<double>(ByteReader& r) { return r.get_double(); }
template <>
std::string get<std::string>(ByteReader& r) { return r.get_string(); }
template <>
std::vector<double> get<std::vector<double>>(ByteReader& r) { return r.get_doubles(); }
template <>
std::vector<std::int64_t> get<std::vector<std::int64_t>>(ByteReader& r) { return r.get_ints(); }
template <>
std::vector<std::size_t> get<std::vector<std::size_t>>(ByteReader& r) {
    const std::vector<std::int64_t> v = r.get_ints();
    return {v.begin(), v.end()};
}
template <>
std::vector<std::string> get<std::vector<std::string>>(ByteReader& r) {
    const std::int64_t n = r.get_int();
    std::vector<std::string> v;
    for (std::int64_t i = 0; i < n; ++i) v.push_back(r.get_string());
    return v;
}

// A granflow::Error as bytes and back: a BadTable keeps its file and problem, any other its kind
// and text (what the reads of Hdf5File throw).
std::string error_bytes(const Error& e) {
    ByteWriter w;
    w.put(static_cast<std::int64_t>(e.kind()));
    const auto* t = dynamic_cast<const BadTable*>(&e);
    w.put(t ? t->file() : std::string());
    w.put(t ? t->problem() : std::string(e.what()));
    return w.bytes();
}

[[noreturn]] void throw_error_bytes(const std::string& bytes) {
    ByteReader r(bytes);
    const auto kind = static_cast<Error::Kind>(r.get_int());
    std::string file = r.get_string(), text = r.get_string();
    if (kind == Error::Kind::BadTable) throw BadTable(std::move(file), std::move(text));
    throw Error(text, kind);
}

// One answer of the file to one call: its value's bytes, or the Error it threw.
struct Answer {
    bool failed = false;
    std::string bytes;
};

std::string key(char op, const std::string& name) {
    std::string k(1, op);
    return k += name;
}

// ------------------------------------------------ recording (in the child) and replaying (here)

// Serves every call from the file and remembers the answer, keyed by the call and its name.
class Recorder final : public TableReader {
public:
    explicit Recorder(const Hdf5File& f) : f_(f) {}
    const std::string& path() const override { return f_.path(); }
    bool has_dataset(const std::string& n) const override { return note('d', n, [&] { return f_.has_dataset(n); }); }
    bool has_attribute(const std::string& n) const override { return note('a', n, [&] { return f_.has_attribute(n); }); }
    std::vector<std::size_t> shape(const std::string& n) const override { return note('s', n, [&] { return f_.shape(n); }); }
    std::vector<std::string> dataset_names() const override { return note('D', "", [&] { return f_.dataset_names(); }); }
    std::vector<std::string> attribute_names() const override { return note('A', "", [&] { return f_.attribute_names(); }); }
    std::vector<double> read_double(const std::string& n) const override { return note('r', n, [&] { return f_.read_double(n); }); }
    std::vector<std::int64_t> read_int(const std::string& n) const override { return note('i', n, [&] { return f_.read_int(n); }); }
    std::vector<std::string> read_strings(const std::string& n) const override {
        return note('t', n, [&] { return f_.read_strings(n); });
    }
    double attribute_double(const std::string& n) const override { return note('f', n, [&] { return f_.attribute_double(n); }); }
    std::int64_t attribute_int(const std::string& n) const override { return note('n', n, [&] { return f_.attribute_int(n); }); }
    std::string attribute_string(const std::string& n) const override {
        return note('g', n, [&] { return f_.attribute_string(n); });
    }

    // The record: every answer, then whether the reads ended in an Error (and which).
    std::string bytes(const std::string& ended_with) const {
        ByteWriter w;
        w.put(static_cast<std::int64_t>(answers_.size()));
        for (const auto& [k, a] : answers_) w.put(k), put(w, a.failed), w.put(a.bytes);
        w.put(ended_with);
        return w.bytes();
    }

private:
    template <class Get>
    std::invoke_result_t<Get> note(char op, const std::string& name, Get&& get_it) const {
        try {
            auto v = get_it();
            ByteWriter w;
            put(w, v);
            answers_[key(op, name)] = {false, w.bytes()};
            return v;
        } catch (const Error& e) {
            answers_[key(op, name)] = {true, error_bytes(e)};
            throw;
        }
    }

    const Hdf5File& f_;
    mutable std::map<std::string, Answer> answers_;
};

// Serves every call from a Recorder's record: the value, or the Error the file gave the child.
class Replay final : public TableReader {
public:
    Replay(std::string path, const std::string& record) : path_(std::move(path)) {
        ByteReader r(record);
        const std::int64_t n = r.get_int();
        for (std::int64_t i = 0; i < n; ++i) {
            std::string k = r.get_string();
            Answer a;
            a.failed = get<bool>(r);
            a.bytes = r.get_string();
            answers_.emplace(std::move(k), std::move(a));
        }
        ended_with_ = r.get_string();
    }
    const std::string& path() const override { return path_; }
    bool has_dataset(const std::string& n) const override { return answer<bool>('d', n); }
    bool has_attribute(const std::string& n) const override { return answer<bool>('a', n); }
    std::vector<std::size_t> shape(const std::string& n) const override { return answer<std::vector<std::size_t>>('s', n); }
    std::vector<std::string> dataset_names() const override { return answer<std::vector<std::string>>('D', ""); }
    std::vector<std::string> attribute_names() const override { return answer<std::vector<std::string>>('A', ""); }
    std::vector<double> read_double(const std::string& n) const override { return answer<std::vector<double>>('r', n); }
    std::vector<std::int64_t> read_int(const std::string& n) const override { return answer<std::vector<std::int64_t>>('i', n); }
    std::vector<std::string> read_strings(const std::string& n) const override {
        return answer<std::vector<std::string>>('t', n);
    }
    double attribute_double(const std::string& n) const override { return answer<double>('f', n); }
    std::int64_t attribute_int(const std::string& n) const override { return answer<std::int64_t>('n', n); }
    std::string attribute_string(const std::string& n) const override { return answer<std::string>('g', n); }

    // The Error the reads ended with in the child, if the replay did not throw it by itself.
    void rethrow_the_childs_error() const {
        if (!ended_with_.empty()) throw_error_bytes(ended_with_);
    }

private:
    template <class T>
    T answer(char op, const std::string& name) const {
        const auto it = answers_.find(key(op, name));
        if (it == answers_.end())
            throw make_error("read_table: the reads of '", path_, "' asked here for what they did not ask in the child (",
                             op, " '", name, "'): a reader that does not make the same calls twice");
        if (it->second.failed) throw_error_bytes(it->second.bytes);
        ByteReader r(it->second.bytes);
        return get<T>(r);
    }

    std::string path_;
    std::map<std::string, Answer> answers_;
    std::string ended_with_;
};

// The reads in a child: recorded there, replayed here. An Error of the reads in the child comes
// back in the record and is thrown here by the replay itself, with its own type and fields.
void read_isolated(const std::string& path, const std::function<void(const TableReader&)>& read) {
    const std::string record = read_in_child(path, [&] {
        const Hdf5File f = Hdf5File::open_read(path);
        const Recorder r(f);
        std::string ended_with;
        try {
            read(r);
        } catch (const Error& e) {
            ended_with = error_bytes(e);
        }
        return r.bytes(ended_with);
    });
    const Replay replay(path, record);
    read(replay);
    replay.rethrow_the_childs_error();
}

}  // namespace

TableIsolation default_table_isolation() { return g_default.load(std::memory_order_relaxed); }

void set_default_table_isolation(TableIsolation isolation) {
    if (isolation == TableIsolation::Default)
        throw BadInput("table_reader", "'default'", "in-process, child or auto", "", "cannot be the default's own value");
    g_default.store(isolation, std::memory_order_relaxed);
}

const char* isolation_name(TableIsolation isolation) {
    switch (isolation) {
        case TableIsolation::InProcess: return "in-process";
        case TableIsolation::Child: return "child";
        case TableIsolation::Auto: return "auto";
        default: return "default";
    }
}

TableIsolation parse_isolation(const std::string& text, const std::string& key) {
    for (TableIsolation i : {TableIsolation::InProcess, TableIsolation::Child, TableIsolation::Auto, TableIsolation::Default})
        if (text == isolation_name(i)) return i;
    throw BadInput(key, "'" + text + "'", "in-process, child, auto or default", "", "is not a way of reading a table");
}

TableChecksum read_table(const std::string& path, TableIsolation isolation,
                         const std::function<void(const TableReader&)>& read, OnMismatch on_mismatch) {
    const TableChecksum sum = check_table_checksum(path);  // plain reads, before libhdf5 sees the file
    const bool verified = sum.state == TableChecksum::State::Verified;
    if (sum.state == TableChecksum::State::Mismatch && on_mismatch == OnMismatch::Refuse) throw BadTable(path, sum.problem);
    TableIsolation how = isolation == TableIsolation::Default ? default_table_isolation() : isolation;
    if (how == TableIsolation::Auto) how = verified ? TableIsolation::InProcess : TableIsolation::Child;
    if (sum.state == TableChecksum::State::Mismatch && isolation != TableIsolation::InProcess) how = TableIsolation::Child;
    if (how == TableIsolation::Child) {
        read_isolated(path, read);
    } else {
        const Hdf5File f = Hdf5File::open_read(path);
        read(f);
    }
    return sum;
}

}  // namespace granflow
