#pragma once
// The errors of granflow: one base type, Error, and kinds that carry their fields.
//   BadInput       a value outside what is allowed: the parameter, its value, the allowed range,
//                  and why, where the reason is physical;
//   NoConvergence  a solver that stopped short: why, the iterations made and how far it got;
//   BadTable       a coefficient table that cannot be trusted: the file and what is wrong;
//   OutputError    an output that could not be written: the path and why.
// Outer layers add where a value came from (a scene file, a --set, an option) without parsing
// the message: catch by reference, call add_context() or rename(), and `throw;`, which keeps
// the kind. Messages print doubles in their shortest round-trip form.
#include <charconv>
#include <sstream>
#include <stdexcept>
#include <string>

namespace granflow {

namespace detail {
inline void put(std::ostringstream& os, double v) {
    // The shortest text that reads back as the same double: 0.7, not 0.69999999999999996.
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    os.write(buf, r.ptr - buf);
}
template <class T>
void put(std::ostringstream& os, const T& v) {
    os << v;
}
inline void append(std::ostringstream&) {}
template <class T, class... R>
void append(std::ostringstream& os, const T& first, const R&... rest) {
    put(os, first);
    append(os, rest...);
}
}  // namespace detail

/// Concatenates streamable pieces; doubles print exactly, in their shortest form.
template <class... Parts>
std::string concat(const Parts&... parts) {
    std::ostringstream os;
    detail::append(os, parts...);
    return os.str();
}

class Error : public std::runtime_error {
public:
    enum class Kind { General, BadInput, NoConvergence, BadTable, Output };

    explicit Error(const std::string& message, Kind kind = Kind::General)
        : std::runtime_error(message), kind_(kind), body_(message) {}

    Kind kind() const noexcept { return kind_; }
    const char* what() const noexcept override { return text_.empty() ? body_.c_str() : text_.c_str(); }
    /// The message without the context that outer layers added.
    const std::string& body() const noexcept { return body_; }
    /// Prepends "where: " (a scene file, a --set, a command): the outermost context comes first.
    void add_context(const std::string& where) {
        context_ = context_.empty() ? where : where + ": " + context_;
        refresh();
    }

protected:
    void set_body(std::string body) {
        body_ = std::move(body);
        refresh();
    }

private:
    void refresh() { text_ = context_.empty() ? std::string() : context_ + ": " + body_; }
    Kind kind_;
    std::string body_, context_, text_;
};

/// The kind's name, as outputs record it: "General", "BadInput", "NoConvergence", "BadTable", "Output".
inline const char* kind_name(Error::Kind k) noexcept {
    switch (k) {
        case Error::Kind::BadInput: return "BadInput";
        case Error::Kind::NoConvergence: return "NoConvergence";
        case Error::Kind::BadTable: return "BadTable";
        case Error::Kind::Output: return "Output";
        default: return "General";
    }
}

/// "key = value is outside the allowed range R", or with a problem "key = value P; allowed: R";
/// then "; why" where there is a reason.
class BadInput : public Error {
public:
    BadInput(std::string key, std::string value, std::string allowed, std::string why = {}, std::string problem = {})
        : Error(compose(key, value, allowed, why, problem), Kind::BadInput), key_(std::move(key)),
          value_(std::move(value)), allowed_(std::move(allowed)), why_(std::move(why)), problem_(std::move(problem)) {}
    BadInput(std::string key, double value, std::string allowed, std::string why = {}, std::string problem = {})
        : BadInput(std::move(key), concat(value), std::move(allowed), std::move(why), std::move(problem)) {}

    const std::string& key() const noexcept { return key_; }
    const std::string& value() const noexcept { return value_; }
    const std::string& allowed() const noexcept { return allowed_; }
    const std::string& why() const noexcept { return why_; }
    /// The same error under the name the user typed (the library's "source" as "--source").
    void rename(std::string key) {
        key_ = std::move(key);
        set_body(compose(key_, value_, allowed_, why_, problem_));
    }

private:
    static std::string compose(const std::string& k, const std::string& v, const std::string& allowed,
                               const std::string& why, const std::string& problem) {
        std::string m = problem.empty() ? k + " = " + v + " is outside the allowed range " + allowed
                                        : k + " = " + v + " " + problem + "; allowed: " + allowed;
        return why.empty() ? m : m + "; " + why;
    }
    std::string key_, value_, allowed_, why_, problem_;
};

/// A solver that did not converge; it returned nothing. `why` is the whole explanation.
class NoConvergence : public Error {
public:
    NoConvergence(const std::string& why, int iterations, double residual)
        : Error(why, Kind::NoConvergence), iterations_(iterations), residual_(residual) {}
    int iterations() const noexcept { return iterations_; }
    /// How far it got: the last scaled residual (or error estimate) reached.
    double residual() const noexcept { return residual_; }

private:
    int iterations_;
    double residual_;
};

/// "table 'file': problem".
class BadTable : public Error {
public:
    BadTable(std::string file, std::string problem)
        : Error("table '" + file + "': " + problem, Kind::BadTable), file_(std::move(file)), problem_(std::move(problem)) {}
    const std::string& file() const noexcept { return file_; }
    const std::string& problem() const noexcept { return problem_; }

private:
    std::string file_, problem_;
};

/// "cannot write 'path': problem".
class OutputError : public Error {
public:
    OutputError(std::string path, std::string problem)
        : Error("cannot write '" + path + "': " + problem, Kind::Output), path_(std::move(path)),
          problem_(std::move(problem)) {}
    const std::string& path() const noexcept { return path_; }
    /// The same error about another path: the file the user asked for, not its temporary.
    void set_path(std::string path) {
        path_ = std::move(path);
        set_body("cannot write '" + path_ + "': " + problem_);
    }

private:
    std::string path_, problem_;
};

/// Builds a general Error from streamable pieces, as concat().
template <class... Parts>
Error make_error(const Parts&... parts) {
    return Error(concat(parts...));
}

}  // namespace granflow
