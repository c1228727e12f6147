/* FMI 2.0 co-simulation interface of the exported controller step (rhc.export.fmu writes the matching
 * modelDescription.xml from the same layout). One doStep of the controller's period Ts is one rrs_step on the
 * inputs set before it; the outputs are that step's command and telemetry. One instance per process: the
 * solver's workspace is static (rrs_qp.h), so a second fmi2Instantiate is refused with a logged reason. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "rrs_controller.h"
#include "rrs_fmu.h"

/* Value references. Real: the inputs, the command, then the hand-over parameters. */
#define VR_P 0
#define VR_R 1
#define VR_PHI 2
#define VR_PSI 3
#define VR_PSI_REF 4
#define VR_U_OVERRIDE 5
#define VR_COMMAND 6
#define VR_U_HAND_OVER 7
#define VR_X_HAND_OVER 8
#define N_REAL (VR_X_HAND_OVER + RRS_NX)
/* Boolean: the measurement-valid flag, the override flag, whether the step fell back. */
#define VB_VALID 0
#define VB_OVERRIDE 1
#define VB_FALLBACK 2
#define N_BOOL 3
/* Integer: the solver's status and iterations, the fallbacks, then one count per fault kind. */
#define VI_STATUS 0
#define VI_ITERATIONS 1
#define VI_FALLBACKS 2
#define VI_FAULTS 3
#define N_INT (VI_FAULTS + RRS_NFAULTS)

typedef struct {
    rrs_controller c;
    double real[N_REAL];
    fmi2Boolean boolean[N_BOOL];
    fmi2Integer integer[N_INT];
    const fmi2CallbackFunctions *cb;
    char name[64];
} instance;

static int instances;

static void logf_(const instance *s, fmi2Status status, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (s && s->cb && s->cb->logger) s->cb->logger(s->cb->componentEnvironment, s->name, status, "rrs", "%s", msg);
}

/* The start values of modelDescription.xml: zero inputs, the exported controller's hand-over state. */
static void defaults(instance *s)
{
    static const double x0[RRS_NX] = RRS_FMU_X_HAND_OVER;
    memset(s->real, 0, sizeof s->real);
    s->real[VR_U_HAND_OVER] = RRS_FMU_U_HAND_OVER;
    memcpy(s->real + VR_X_HAND_OVER, x0, sizeof x0);
    s->boolean[VB_VALID] = fmi2True;
    s->boolean[VB_OVERRIDE] = fmi2False;
    s->boolean[VB_FALLBACK] = fmi2False;
    memset(s->integer, 0, sizeof s->integer);
}

/* The filter's start: the hand-over state with its stationary covariance, and the screening's innovation
 * statistics and sample count as the exported controller's filter left them, so that a filter warmed on the
 * open-loop record (RHCController.warm_start) has its gate open from the first step. */
static void start(instance *s)
{
    static const double nu_var[RRS_NY] = RRS_FMU_NU_VAR;
    rrs_reset(&s->c, s->real + VR_X_HAND_OVER);
    s->c.kf.since_reset = RRS_FMU_SINCE_RESET;
    memcpy(s->c.kf.nu_var, nu_var, sizeof nu_var);
}

static void telemetry(instance *s)
{
    long counts[RRS_NFAULTS];
    s->real[VR_COMMAND] = s->c.plan[0];
    s->boolean[VB_FALLBACK] = s->c.last_used_fallback ? fmi2True : fmi2False;
    s->integer[VI_STATUS] = (fmi2Integer)s->c.last_status;
    s->integer[VI_ITERATIONS] = (fmi2Integer)s->c.last_iterations;
    s->integer[VI_FALLBACKS] = (fmi2Integer)s->c.fallback_count;
    rrs_fault_counts(&s->c, counts);
    for (int k = 0; k < RRS_NFAULTS; k++) s->integer[VI_FAULTS + k] = (fmi2Integer)counts[k];
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging)
{
    instance *s;
    instance probe = {0};
    (void)location;
    (void)visible;
    (void)logging;
    probe.cb = cb;
    snprintf(probe.name, sizeof probe.name, "%s", name ? name : "rrs");
    if (!cb || !cb->allocateMemory || !cb->freeMemory) return NULL;
    if (type != fmi2CoSimulation) {
        logf_(&probe, fmi2Error, "this FMU is for co-simulation only");
        return NULL;
    }
    if (!guid || strcmp(guid, RRS_FMU_GUID) != 0) {
        logf_(&probe, fmi2Error, "GUID %s is not this FMU's (%s)", guid ? guid : "(null)", RRS_FMU_GUID);
        return NULL;
    }
    if (instances > 0) {
        logf_(&probe, fmi2Error, "one instance per process: the solver's generated workspace is static, and an "
              "instance is already running");
        return NULL;
    }
    s = cb->allocateMemory(1, sizeof(instance));
    if (!s) return NULL;
    *s = probe;
    defaults(s);
    start(s);
    instances++;
    return s;
}

void fmi2FreeInstance(fmi2Component c)
{
    instance *s = c;
    if (!s) return;
    instances--;
    s->cb->freeMemory(s);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[])
{
    (void)c;
    (void)on;
    (void)n;
    (void)cats;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDefined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDefined, fmi2Real stop)
{
    (void)c;
    (void)tolDefined;
    (void)tol;
    (void)start;
    (void)stopDefined;
    (void)stop;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    (void)c;
    return fmi2OK;
}

/* The hand-over: the filter starts from the parameter state, the previous command from the parameter (clipped to
 * the magnitude bound, as the study's hand-over clips the autopilot's last command). */
fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    instance *s = c;
    double u = s->real[VR_U_HAND_OVER];
    for (int i = 0; i < RRS_NX; i++)
        if (!isfinite(s->real[VR_X_HAND_OVER + i])) {
            logf_(s, fmi2Error, "hand-over state entry %d is not finite", i);
            return fmi2Error;
        }
    if (!isfinite(u)) {
        logf_(s, fmi2Error, "the hand-over command u_hand_over is not finite");
        return fmi2Error;
    }
    start(s);
    s->c.u_prev = u < -RRS_U_MAX ? -RRS_U_MAX : u > RRS_U_MAX ? RRS_U_MAX : u;
    s->real[VR_COMMAND] = s->c.u_prev;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    (void)c;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    instance *s = c;
    defaults(s);
    start(s);
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior)
{
    instance *s = c;
    double y[RRS_NY], u;
    (void)t;
    (void)noSetPrior;
    if (!(fabs(h - RRS_TS) <= 1e-9 * RRS_TS)) {
        logf_(s, fmi2Error, "communication step %.17g s: this controller steps only at its period %.17g s", h, RRS_TS);
        return fmi2Error;
    }
    for (int i = 0; i < RRS_NY; i++) y[i] = s->real[VR_P + i];
    if (rrs_step(&s->c, s->boolean[VB_VALID] ? y : NULL, s->boolean[VB_OVERRIDE] ? &s->real[VR_U_OVERRIDE] : NULL,
                 &s->real[VR_PSI_REF], &u) != RRS_OK) {
        logf_(s, fmi2Error, "psi_ref is not a finite heading in rad");
        return fmi2Error;
    }
    telemetry(s);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[])
{
    instance *s = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_REAL) return fmi2Error;
        v[i] = s->real[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[])
{
    instance *s = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_REAL || vr[i] == VR_COMMAND) {
            logf_(s, fmi2Error, "real value reference %u cannot be set", vr[i]);
            return fmi2Error;
        }
        s->real[vr[i]] = v[i];
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[])
{
    instance *s = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_INT) return fmi2Error;
        v[i] = s->integer[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[])
{
    (void)vr;
    (void)v;
    if (n > 0) logf_(c, fmi2Error, "the integer variables are outputs");
    return n > 0 ? fmi2Error : fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[])
{
    instance *s = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_BOOL) return fmi2Error;
        v[i] = s->boolean[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[])
{
    instance *s = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != VB_VALID && vr[i] != VB_OVERRIDE) {
            logf_(s, fmi2Error, "boolean value reference %u cannot be set", vr[i]);
            return fmi2Error;
        }
        s->boolean[vr[i]] = v[i];
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[])
{
    (void)c;
    (void)vr;
    (void)v;
    return n > 0 ? fmi2Error : fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[])
{
    (void)c;
    (void)vr;
    (void)v;
    return n > 0 ? fmi2Error : fmi2OK;
}

/* What modelDescription.xml declares unsupported (no FMU state, no derivatives, no asynchronous steps). */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *st)
{
    (void)c;
    (void)st;
    return fmi2Error;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate st)
{
    (void)c;
    (void)st;
    return fmi2Error;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *st)
{
    (void)c;
    (void)st;
    return fmi2Error;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate st, size_t *size)
{
    (void)c;
    (void)st;
    (void)size;
    return fmi2Error;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate st, fmi2Byte b[], size_t size)
{
    (void)c;
    (void)st;
    (void)b;
    (void)size;
    return fmi2Error;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t size, fmi2FMUstate *st)
{
    (void)c;
    (void)b;
    (void)size;
    (void)st;
    return fmi2Error;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[])
{
    (void)c;
    (void)u;
    (void)nu;
    (void)z;
    (void)nz;
    (void)dv;
    (void)dz;
    return fmi2Error;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real v[])
{
    (void)c;
    (void)vr;
    (void)n;
    (void)order;
    (void)v;
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real v[])
{
    (void)c;
    (void)vr;
    (void)n;
    (void)order;
    (void)v;
    return fmi2Error;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    (void)c;
    return fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v)
{
    (void)c;
    (void)k;
    (void)v;
    return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v)
{
    (void)c;
    (void)k;
    (void)v;
    return fmi2Discard;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v)
{
    (void)c;
    (void)k;
    (void)v;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v)
{
    (void)c;
    (void)k;
    (void)v;
    return fmi2Discard;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v)
{
    (void)c;
    (void)k;
    (void)v;
    return fmi2Discard;
}
