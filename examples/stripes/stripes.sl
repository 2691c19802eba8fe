/* stripes: antialiased stripes along s, lit like matte. The worked example of docs/shading.md. */
surface stripes(float Kd = 0.8; float frequency = 8; color stripe = color (0.8, 0.1, 0.1);)
{
    normal Nf = faceforward(normalize(N), I);
    /* filterstep widens the edge by the stripe's footprint, so stripes do not alias. */
    float w = filterstep(0.5, mod(s * frequency, 1));
    color base = mix(Cs, stripe, w);
    Oi = Os;
    Ci = Os * base * (0.2 * ambient() + Kd * diffuse(Nf));
}
