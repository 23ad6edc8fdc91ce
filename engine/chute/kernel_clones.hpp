#pragma once
// CHUTE_KERNEL_CLONES: one clone of a hot loop per instruction set, chosen
// when the program is loaded by an ifunc resolver, so that one generic
// binary runs the wide vectors of the machine it is on. The engine is built
// without floating-point contraction (engine/CMakeLists.txt), so every clone
// gives the same bits. A sanitizer build has one clone only: the resolver
// runs before the sanitizer's runtime is up, and an instrumented resolver
// crashes there (ThreadSanitizer).
#if defined(CHUTE_SANITIZE)
#define CHUTE_KERNEL_CLONES
#else
#define CHUTE_KERNEL_CLONES [[gnu::target_clones("default", "avx2", "avx512f")]]
#endif
