#pragma once
// The one error type of granflow. Every message names the parameter (or file and dataset),
// the offending value and what was allowed.
#include <sstream>
#include <stdexcept>
#include <string>

namespace granflow {

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& what) : std::runtime_error(what) {}
};

namespace detail {
inline void append(std::ostringstream&) {}
template <class T, class... R>
void append(std::ostringstream& os, const T& first, const R&... rest) {
    os << first;
    append(os, rest...);
}
}  // namespace detail

/// Builds an Error from streamable pieces, with doubles at full precision.
template <class... Parts>
Error make_error(const Parts&... parts) {
    std::ostringstream os;
    os.precision(17);
    detail::append(os, parts...);
    return Error(os.str());
}

}  // namespace granflow
