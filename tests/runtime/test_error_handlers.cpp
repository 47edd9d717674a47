// A host program's GSL error handler and HDF5 error printing survive granflow's calls (issue 14):
// granflow turns them off only while it works, and puts the program's back.
#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_ellint.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <string>
#include <thread>

#include "../common/TestSupport.hpp"
#include "granflow/tables/CoefficientSource.hpp"
#include "granflow/base/ErrorHandlers.hpp"
#include "granflow/model/ExactCoefficients.hpp"
#include "granflow/io/Hdf5File.hpp"

using namespace granflow;

namespace {

int gsl_calls = 0;
void host_gsl_handler(const char*, const char*, int, int) { ++gsl_calls; }
herr_t host_hdf5_printer(hid_t, void*) { return 0; }

bool H5is_library_threadsafe_ok() {
    hbool_t ts = false;
    return H5is_library_threadsafe(&ts) >= 0 && ts;
}

}  // namespace

TEST(ErrorHandlers, TheHostsGslHandlerIsBackAfterEveryCall) {
    gsl_error_handler_t* before = gsl_set_error_handler(&host_gsl_handler);
    exact_coefficients(20.0);
    const CoefficientSource t = CoefficientSource::table(GRANFLOW_DEFAULT_TABLE);
    (void)t.at(33.0);
    EXPECT_EQ(gsl_set_error_handler(&host_gsl_handler), &host_gsl_handler);
    // Inside a scope a GSL error is a return code, not a call of the host's handler ...
    gsl_calls = 0;
    {
        const GslErrorsOff off;
        const GslErrorsOff nested;
        gsl_sf_result r;
        EXPECT_NE(gsl_sf_ellint_RD_e(-1.0, 1.0, 1.0, GSL_PREC_DOUBLE, &r), GSL_SUCCESS);
    }
    EXPECT_EQ(gsl_calls, 0);
    // ... and after it the host's handler hears of the next one.
    gsl_sf_result r;
    EXPECT_NE(gsl_sf_ellint_RD_e(-1.0, 1.0, 1.0, GSL_PREC_DOUBLE, &r), GSL_SUCCESS);
    EXPECT_EQ(gsl_calls, 1);
    gsl_set_error_handler(before);
}

TEST(ErrorHandlers, TheHostsHdf5PrintingIsBackAfterAFileIsClosed) {
    H5E_auto2_t old_func = nullptr;
    void* old_data = nullptr;
    H5Eget_auto2(H5E_DEFAULT, &old_func, &old_data);
    int tag = 0;
    H5Eset_auto2(H5E_DEFAULT, &host_hdf5_printer, &tag);
    test::TempDir d;
    {
        Hdf5File f = Hdf5File::create((d.path / "x.h5").string());
        H5E_auto2_t inside = nullptr;
        void* inside_data = nullptr;
        H5Eget_auto2(H5E_DEFAULT, &inside, &inside_data);
        EXPECT_EQ(inside, nullptr) << "quiet while granflow works";
        f.close();
    }
    H5E_auto2_t after = nullptr;
    void* after_data = nullptr;
    H5Eget_auto2(H5E_DEFAULT, &after, &after_data);
    EXPECT_EQ(after, &host_hdf5_printer);
    EXPECT_EQ(after_data, &tag);
    H5Eset_auto2(H5E_DEFAULT, old_func, old_data);
}

TEST(ErrorHandlers, AHandlerTheHostSetsDuringAScopeStays) {
    gsl_error_handler_t* before = gsl_set_error_handler(nullptr);
    {
        const GslErrorsOff off;
        gsl_set_error_handler(&host_gsl_handler);  // e.g. from a progress callback
    }
    EXPECT_EQ(gsl_set_error_handler(before), &host_gsl_handler);
}

TEST(ErrorHandlers, Hdf5PrintingIsPerThread) {
    // Debian's HDF5 is thread-safe: each thread has its own error stack and printing. A file
    // open in this thread leaves another thread's printing as that thread had it.
    test::TempDir d;
    Hdf5File f = Hdf5File::create((d.path / "x.h5").string());
    H5E_auto2_t other = nullptr;
    void* other_data = nullptr;
    H5E_auto2_t mine = reinterpret_cast<H5E_auto2_t>(1);
    std::thread([&] { H5Eget_auto2(H5E_DEFAULT, &other, &other_data); }).join();
    H5Eget_auto2(H5E_DEFAULT, &mine, nullptr);
    EXPECT_EQ(mine, nullptr);
    if (H5is_library_threadsafe_ok()) {
        EXPECT_NE(other, nullptr) << "the other thread's default printer";
    }
    f.close();
}
