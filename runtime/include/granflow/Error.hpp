#pragma once
// The one error type of granflow. Every message names the parameter (or file and dataset),
// the offending value and what was allowed.
#include <charconv>
#include <sstream>
#include <stdexcept>
#include <string>

namespace granflow {

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& what) : std::runtime_error(what) {}
};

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

/// Builds an Error from streamable pieces, as concat().
template <class... Parts>
Error make_error(const Parts&... parts) {
    return Error(concat(parts...));
}

}  // namespace granflow
