/* A host without Python for tests/test_export.py: loads an FMI 2.0 co-simulation FMU's library, steps it on the
 * inputs of a CSV file and writes its rudder commands, one a line.
 * Usage: fmu_host LIBRARY GUID STEP_S INPUTS.csv
 * Each input line: valid p r phi psi override u_prev psi_ref_given psi_ref (value references of rrs_fmu.c). */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    va_list ap;
    (void)env;
    va_start(ap, message);
    fprintf(stderr, "%s [%s, %d]: ", name, category, (int)status);
    vfprintf(stderr, message, ap);
    fputc('\n', stderr);
    va_end(ap);
}

#define LOAD(name) name##TYPE *name = (name##TYPE *)dlsym(lib, #name); if (!name) return 2

int main(int argc, char **argv)
{
    void *lib;
    double h, t = 0.0;
    FILE *in;
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    if (argc != 5) return 2;
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "%s\n", dlerror());
        return 2;
    }
    h = atof(argv[3]);
    LOAD(fmi2Instantiate);
    LOAD(fmi2SetupExperiment);
    LOAD(fmi2EnterInitializationMode);
    LOAD(fmi2ExitInitializationMode);
    LOAD(fmi2SetReal);
    LOAD(fmi2SetBoolean);
    LOAD(fmi2GetReal);
    LOAD(fmi2DoStep);
    LOAD(fmi2Terminate);
    LOAD(fmi2FreeInstance);
    fmi2Component c = fmi2Instantiate("host", fmi2CoSimulation, argv[2], "", &cb, fmi2False, fmi2False);
    if (!c || fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK
        || fmi2EnterInitializationMode(c) != fmi2OK || fmi2ExitInitializationMode(c) != fmi2OK)
        return 3;
    in = fopen(argv[4], "r");
    if (!in) return 2;
    for (;;) {
        int valid, override, given;
        double y[4], u_prev, psi_ref, u;
        const fmi2ValueReference vy[4] = {0, 1, 2, 3}, vu = 5, vpsi = 4, vcmd = 6, vb[2] = {0, 1};
        if (fscanf(in, "%d %lf %lf %lf %lf %d %lf %d %lf", &valid, &y[0], &y[1], &y[2], &y[3], &override, &u_prev,
                   &given, &psi_ref) != 9)
            break;
        fmi2Boolean flags[2] = {valid ? fmi2True : fmi2False, override ? fmi2True : fmi2False};
        fmi2SetBoolean(c, vb, 2, flags);
        if (valid) fmi2SetReal(c, vy, 4, y);
        if (override) fmi2SetReal(c, &vu, 1, &u_prev);
        if (given) fmi2SetReal(c, &vpsi, 1, &psi_ref);
        if (fmi2DoStep(c, t, h, fmi2True) != fmi2OK) return 4;
        fmi2GetReal(c, &vcmd, 1, &u);
        printf("%.17g\n", u);
        t += h;
    }
    fclose(in);
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    return 0;
}
