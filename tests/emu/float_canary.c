/* Deliberately uses float and double: tests/emu/nofloat.py must flag this object, which
 * shows that its check can fail. Never linked into firmware. */
float fxl_canary_f(float a, float b);
double fxl_canary_d(double a, int i);

float fxl_canary_f(float a, float b) { return a * b + 1.0f; }
double fxl_canary_d(double a, int i) { return a / (double)i; }
