#pragma once
// Where a scene's coefficients come from: the table (fast, interpolated) or the exact Carlson
// evaluation. Both answer the same batch call.
#include <memory>
#include <span>
#include <string>

#include "granflow/tables/CoefficientTable.hpp"
#include "granflow/model/Coefficients.hpp"

namespace granflow {

class CoefficientSource {
public:
    enum class Kind { Table, Exact };
    /// The table at `path` (empty: the shipped table, found at run time by find_table(),
    /// DataFiles.hpp), reading only `quantities`.
    static CoefficientSource table(const std::string& path = {}, unsigned quantities = kAllQuantities);
    static CoefficientSource exact();
    /// Parses "table" or "exact"; an Error names the allowed values.
    static Kind parse_kind(const std::string& s);

    Kind kind() const { return kind_; }
    const CoefficientTable* table_or_null() const { return table_.get(); }

    /// Batch: the coefficients at each phi [deg]; `error` (optional, same size) gets absolute
    /// error estimates. Table: only the loaded quantities are set, the others are NaN.
    void evaluate(std::span<const double> phi_deg, std::span<Coefficients> out,
                  std::span<Coefficients> error = {}) const;
    /// The batch of one.
    Coefficients at(double phi_deg) const;

private:
    Kind kind_ = Kind::Exact;
    std::shared_ptr<const CoefficientTable> table_;
};

}  // namespace granflow
