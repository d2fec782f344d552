"""Array layouts of the cylinder kernel (sim_core.cylinder.kernel): the index of every entry of the packed
parameter vector P, the state vector, the manifold vector, the command rows, the rate vector and the output
columns per degree. Integers only, read by the jitted kernel as compile-time constants."""
from __future__ import annotations

# ---- packed parameter vector -------------------------------------------------------------------------
(P_RCRANK, P_ROD, P_APIST, P_VCM, P_VPRE, P_BORE, P_DPRE, P_APREW, P_STROKE,
 P_IVO, P_IVC, P_EVO, P_EVC, P_DI, P_LI, P_NI, P_DE, P_LE, P_NE, P_CD0, P_CD1, P_LDF,
 P_CDA_THR, P_LIN, P_NMIN, P_NMAX, P_STAB,
 P_K1P, P_K2P, P_ACTP, P_K1M, P_K2M, P_ACTM, P_X, P_M, P_SMDREF, P_RHOF,
 P_AM, P_AP, P_B, P_CRAD, P_TW, P_DTPIST, P_DTHEAD, P_DTPRE, P_MREC, P_PCC, P_THRLIM, P_NMINC, P_XCH, P_OVLALLOW, P_CAM) = range(52)
NCAM = 7                         # cam vector (geometry.cam_vector) at P[P_CAM:P_CAM + NCAM]
CDN = 8                          # C_D(L/D) tables: L/D points, C_D points, count (geometry.CD_TABLE_MAX)
P_CDI = P_CAM + NCAM             # intake table: P[P_CDI:+CDN] L/D, P[P_CDI+CDN:+CDN] C_D, P[P_CDI+2CDN] n
P_CDE = P_CDI + 2 * CDN + 1      # exhaust table
NPARAM = P_CDE + 2 * CDN + 1

# ---- state vector ------------------------------------------------------------------------------------
S_MM, S_UM, S_TM, S_MP, S_UP, S_TP = 0, 4, 5, 6, 10, 11
S_LIQM, S_PREPM, S_LIQP, S_PREPP, S_MIM, S_MIP, S_K1S, S_BURNC, S_BURNLAST = 12, 13, 14, 15, 16, 17, 18, 19, 20
NSTATE = 21
BURN_ACTIVE_KG_PER_DEG = 1e-7   # combustion counts as active (finer sub-steps) above this burn rate (~0.07 % of the nominal fuel per deg)
BURN_FULL_KG_PER_DEG = 3e-6     # ... and gets all min_substeps_combustion from this rate on (fewer below, in proportion)

# ---- manifold vector: p, T, R, gamma, h, s, y[4] -------------------------------------------------------
M_P, M_T, M_R, M_G, M_H, M_S, M_Y = 0, 1, 2, 3, 4, 5, 6
NMAN = 10

# ---- command rows: theta_start (engine deg), duration, mass, mean_dp, injected so far ---------------
C_TH, C_DUR, C_MASS, C_DP, C_DONE = 0, 1, 2, 3, 4
NCMD = 5

# ---- rate vector (per second) from one evaluation -------------------------------------------------------
(K_MI, K_HI, K_ME, K_HE, K_MT, K_HT, K_QM, K_QP, K_W, K_LIQ, K_PREP,
 K_TM, K_TP, K_PM, K_PP, K_CVM, K_CVP, K_RM, K_RP, K_DS, K_D2S, K_VM, K_LI, K_LE, K_XS) = (
    0, 4, 5, 9, 10, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33)
NK = 34

# ---- output columns per degree ---------------------------------------------------------------------------
(O_PM, O_TM, O_VM, O_MM, O_LIQM, O_PREPM, O_PP, O_TP, O_VP, O_MP, O_LIQP, O_PREPP,
 O_W, O_QM, O_QP, O_QTM, O_QTP, O_INJ, O_FBM, O_FBP,
 O_MI, O_HI, O_SI, O_ME, O_HE, O_SE, O_MT, O_HT, O_ST,
 O_TQG, O_TQI, O_TQF, O_NSUB, O_FUEX) = (0, 1, 2, 3, 7, 8, 9, 10, 11, 12, 16, 17,
                                         18, 19, 20, 21, 22, 23, 24, 25,
                                         26, 30, 31, 32, 36, 37, 38, 42, 43,
                                         44, 45, 46, 47, 48)
NOUT = 49
