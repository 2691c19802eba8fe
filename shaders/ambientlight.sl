/* ambientlight: light without a direction (RI 3.2 Appendix A). */
light ambientlight(float intensity = 1; color lightcolor = 1;)
{
    Cl = intensity * lightcolor;
}
