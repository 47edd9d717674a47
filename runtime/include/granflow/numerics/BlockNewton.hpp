#pragma once
// Generic numerics for a two-field boundary-value problem on n nodes with one border unknown (the
// chute's s, m and a; any problem with two unknowns per node and one global one): the bordered
// block-tridiagonal Newton matrix, its O(n) solve, and a damped Newton iteration on a system whose
// Jacobian has that form. The problem supplies its residual and Jacobian (NewtonSystem).
//
// Layout of an unknown vector X of size 2n + 1 (n nodes): the first unknown of every node
// X[0..n-1] (the chute's s), the second X[n..2n-1] (m), then the border unknown X[2n] (a).
#include <array>
#include <vector>

namespace granflow::numerics {

/// The Newton matrix: per node i, the 2x2 blocks coupling (first row, second row) to the two
/// unknowns at i - 1 (L), i (D) and i + 1 (U), the column c of the border unknown; and one border
/// row, border_S X[2n - 1] + sum_k border_s[k] X[n - 1 - k] + border_a X[2n] (for the chute:
/// h(m_N) - tan(delta) - tau_c/a, linearised; tau_c, the Johnson-Jackson wall's, reaches the
/// last kBorderReach values of s).
struct Blocks {
    static constexpr int kBorderReach = 7;
    struct Node {
        double L[4] = {}, D[4] = {}, U[4] = {}, c[2] = {};  // row-major 2x2
    };
    std::vector<Node> node;
    double border_S = 1, border_a = 0;
    double border_s[kBorderReach] = {};
};

/// Scratch space of solve_blocks, kept between solves to avoid allocations.
struct BlockWork {
    std::vector<std::array<double, 4>> inv, y;
};

/// Solves J x = rhs (both in the layout above) for the bordered block-tridiagonal J: block Thomas
/// elimination carrying the border column, then the border unknown from the border row, then back
/// substitution. O(n), no fill-in, no pivoting: a zero or non-finite 2x2 pivot is an Error.
void solve_blocks(const Blocks& J, const std::vector<double>& rhs, std::vector<double>& x, BlockWork& work);

/// A system R(X) = 0 with a bordered block-tridiagonal Jacobian, for damped_newton.
class NewtonSystem {
public:
    virtual ~NewtonSystem() = default;
    /// R at X and its Jacobian J. Throws Error where X is outside the equations' domain.
    virtual void evaluate(const std::vector<double>& X, std::vector<double>& R, Blocks& J) = 0;
    /// The max-norm of R, each equation over its own size.
    virtual double scaled_norm(const std::vector<double>& R, const std::vector<double>& X) const = 0;
    /// The max-norm of a step dX relative to the size of X.
    virtual double relative_step(const std::vector<double>& dX, const std::vector<double>& X) const = 0;
    /// Maps a trial point into the domain where it can; false rejects the trial unevaluated.
    virtual bool admit(std::vector<double>&) const { return true; }
};

struct NewtonOptions {
    int max_iterations = 60;
    int max_halvings = 30;
    double tolerance = 1e-13;  ///< stop at a scaled residual below this
    double accept = 1e-10;     ///< converged at a scaled residual below this
    double rounding = 1e-13;   ///< a relative step below this is rounding: stop (once accepted)
};

struct NewtonResult {
    int iterations = 0;
    double residual = 0;              ///< the scaled residual at the returned X
    bool converged = false;           ///< residual < accept
    bool left_domain = false;         ///< some trial step was outside the domain (evaluate threw)
    std::vector<double> history;      ///< the scaled residual after each iteration, from the start
};

/// Work vectors of damped_newton (about 0.4 kB per node). The caller owns them and builds its
/// result while they are live, as the solver did before the split: the result then tends to sit
/// above them on the heap, which reuses them from solve to solve. (Freed first, glibc could trim
/// them off the top of the heap and fault them in again in the next solve: up to 30% of a
/// 1601-point solve in a benchmark loop.)
struct NewtonWork {
    std::vector<double> R, R2, dX, Z, neg;
    Blocks J, J2;
    BlockWork blocks;
};

/// Newton's method from X, damped: each step is halved until the scaled residual falls. Stops
/// below the tolerance, at a step that is rounding, when no damped step lowers the residual, or
/// after max_iterations. On return the system's last evaluate() was at X.
NewtonResult damped_newton(NewtonSystem& f, std::vector<double>& X, NewtonWork& work, const NewtonOptions& o = {});
/// The same with its own work vectors.
inline NewtonResult damped_newton(NewtonSystem& f, std::vector<double>& X, const NewtonOptions& o = {}) {
    NewtonWork work;
    return damped_newton(f, X, work, o);
}

}  // namespace granflow::numerics
