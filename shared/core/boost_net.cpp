// Boost.Asio's and Boost.Beast's own (non-template) functions, compiled once
// here instead of inline in every file that includes them: leadtime_shared
// and everything linking it build with BOOST_ASIO_SEPARATE_COMPILATION and
// BOOST_BEAST_SEPARATE_COMPILATION (shared/CMakeLists.txt).

#include <boost/asio/impl/src.hpp>
#include <boost/beast/src.hpp>
