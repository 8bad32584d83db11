#pragma once
// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility>, which GCC 12
// in C++20 mode rejects; include it first. Every Asio user in this library includes this header.
#include <utility>
// (keep the order)
#include <boost/asio.hpp>
