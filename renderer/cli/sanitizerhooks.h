// What sanitized builds of penumbra and of the tests tell AddressSanitizer and LeakSanitizer
// (each executable's main includes this once).
#pragma once

#if defined(__SANITIZE_ADDRESS__)
// LeakSanitizer tells glibc's TLS layout apart by an address's offset in its page and, by
// chance of the layout, takes a newer glibc's dynamic TLS block for 2.19's (google/sanitizers
// #1322): its leak check then scans a bogus range and dies ("Tracer caught signal 11") after a
// run that loaded the image plugin. So dynamic TLS is not tracked; the static TLS still is.
// libmcpp looks a name up by memcmp over the name's length against shorter macro names (its
// symbol table): the comparison ends at their terminating NUL, so the bytes past it never
// decide anything, but strict memcmp checking reports them (the shader fuzzer found it with a
// long identifier). Only the bytes a comparison depends on are checked.
extern "C" const char *__asan_default_options() {
    return "intercept_tls_get_addr=0:strict_memcmp=0";
}

// libmcpp (the shading language's preprocessor, a Debian package) keeps a few small blocks of
// each run that it never frees: tens of bytes a shader source, not ours to mend.
extern "C" const char *__lsan_default_suppressions() { return "leak:libmcpp\n"; }
#endif
