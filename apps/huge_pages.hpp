// Transparent huge pages for the heap. Meshing touches hundreds of MB in small blocks (CGAL
// cells, hash nodes); on 4 KB pages that is one page fault per 4 KB (actin-dimer: 108,000).
// glibc backs its heap with huge pages only when its tunable glibc.malloc.hugetlb is set before
// the process starts, so the programs restart themselves once with it set.
#pragma once

namespace skinmesh::apps {

// Re-executes this program (/proc/self/exe, same arguments) with GLIBC_TUNABLES set to
// glibc.malloc.hugetlb=1, unless GLIBC_TUNABLES is already set (the user's own choice, or this
// is the restarted process), SKINMESH_NO_HUGE_PAGES is set, or the process runs under Valgrind
// (whose tools an exec would leave). Returns only when it did not restart.
void restart_with_huge_pages(char** argv);

}  // namespace skinmesh::apps
