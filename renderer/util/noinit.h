// An allocator whose resize() leaves new elements of trivial types uninitialised, for scratch
// vectors that grow by a batch, are written, then shrink to what was kept (no memset per batch).
#pragma once

#include <memory>
#include <new>
#include <type_traits>
#include <utility>

namespace penumbra {

template <typename T, typename A = std::allocator<T>>
struct NoInitAllocator : A {
    using traits = std::allocator_traits<A>;
    template <typename U>
    struct rebind {
        using other = NoInitAllocator<U, typename traits::template rebind_alloc<U>>;
    };
    using A::A;

    template <typename U>
    void construct(U *p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        ::new (static_cast<void *>(p)) U;  // default-initialised: no value for trivial types
    }
    template <typename U, typename... Args>
    void construct(U *p, Args &&...args) {
        traits::construct(static_cast<A &>(*this), p, std::forward<Args>(args)...);
    }
};

}  // namespace penumbra
