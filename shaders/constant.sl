/* constant: the surface's own colour, unlit (RI 3.2 Appendix A). */
surface constant()
{
    Oi = Os;
    Ci = Os * Cs;
}
