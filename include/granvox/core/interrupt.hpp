/// @file interrupt.hpp  A cancellation point for long computations: every evaluation of a
/// minimiser's objective calls check_interrupt(), which calls the thread's interrupt hook when
/// one is set. The hook cancels the computation by throwing; granvox code lets the exception
/// through, and every minimiser leaves its state vector at the last finite point it evaluated.
///
/// Nothing is set by default (a null pointer test per evaluation). The Python module sets a hook
/// that, every few hundred evaluations, takes the GIL and asks Python for pending signals, so
/// Ctrl-C stops a jamming or a finite-strain measurement within milliseconds:
///
///   granvox::interrupt_hook = [] { if (stop_requested()) throw my_stop{}; };
///   granvox::jam(scene, x, prm);   // throws my_stop when asked to stop
///   granvox::interrupt_hook = nullptr;
#pragma once

namespace granvox {

/// The calling thread's hook (none by default), called by check_interrupt(); it throws to cancel.
inline thread_local void (*interrupt_hook)() = nullptr;

/// Calls the thread's interrupt hook if one is set.
inline void check_interrupt() {
    if (interrupt_hook != nullptr)
        interrupt_hook();
}

} // namespace granvox
