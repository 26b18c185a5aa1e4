#pragma once

#include <stdexcept>
#include <type_traits>
#include <utility>
#include <variant>

#include "core/base/error.h"

namespace ls {

// Either a value or an Error. Accessing the wrong side is a broken invariant and throws
// std::logic_error; expected failures travel as values.
template <typename T>
class [[nodiscard]] Result {
public:
    Result(T value) : m_state(std::in_place_index<0>, std::move(value)) {}
    Result(Error error) : m_state(std::in_place_index<1>, std::move(error)) {}

    bool ok() const { return m_state.index() == 0; }
    explicit operator bool() const { return ok(); }

    T& value() & {
        check();
        return std::get<0>(m_state);
    }
    const T& value() const& {
        check();
        return std::get<0>(m_state);
    }
    T&& value() && {
        check();
        return std::get<0>(std::move(m_state));
    }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }

    const Error& error() const {
        if (ok())
            throw std::logic_error("Result::error() called on a value");
        return std::get<1>(m_state);
    }

private:
    void check() const {
        if (!ok())
            throw std::logic_error("Result::value() on error: " + std::get<1>(m_state).message);
    }
    std::variant<T, Error> m_state;
};

// Success or an Error, for operations that produce nothing.
template <>
class [[nodiscard]] Result<void> {
public:
    Result() = default;
    Result(Error error) : m_error(std::move(error)), m_ok(false) {}

    bool ok() const { return m_ok; }
    explicit operator bool() const { return m_ok; }
    const Error& error() const {
        if (m_ok)
            throw std::logic_error("Result<void>::error() called on success");
        return m_error;
    }

private:
    Error m_error;
    bool m_ok = true;
};

using Status = Result<void>;

}  // namespace ls

// Propagates an error from an expression returning Result<...>/Status.
#define LS_TRY(expr)                     \
    do {                                 \
        auto&& lsTryResult_ = (expr);    \
        if (!lsTryResult_.ok())          \
            return lsTryResult_.error(); \
    } while (0)

#define LS_CONCAT_INNER(a, b) a##b
#define LS_CONCAT(a, b) LS_CONCAT_INNER(a, b)
// Declares `decl` from a Result's value, or returns its error.
#define LS_ASSIGN_OR_RETURN(decl, expr)                \
    auto LS_CONCAT(lsResult_, __LINE__) = (expr);      \
    if (!LS_CONCAT(lsResult_, __LINE__).ok())          \
        return LS_CONCAT(lsResult_, __LINE__).error(); \
    decl = std::move(LS_CONCAT(lsResult_, __LINE__)).value()
