"""The walks: the normal walk's start, the amputee walk, the comparison of both."""
