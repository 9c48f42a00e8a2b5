# Floor response spectra over the suite of studies/suite.yaml (the same 8 records, the same
# ASCE 7 target and factors), at two buildings: T_s = 0.2 s (stiff, short period) and
# T_s = 1.0 s (flexible), for the friction coefficients of the friction study.
#
# What equipment on the machine's floor and mat is qualified with: the 2 % and 5 %-damped
# spectra of the absolute acceleration at floor N (`floor`, where the machine stands), on the
# machine's mat (`mat`, what the machine feels above its isolator) and of the input
# (`ground`), per run, and their mean, median and 16/84 % over the 8 records
# (`spectra_statistics`, docs/ground-motions.md). The runs are those of studies/suite.yaml at
# these two periods (the same run ids); this study asks for their spectra, which the whole
# friction grid does not need. 8 records x 2 T_s x (5 mu x 3 isolated + 1 fixed) = 256 runs.
#
#   rfbi sweep studies/suite_floor_spectra.yaml
#   rfbi plot-spectra results/suite-floor-spectra --out floor-spectra.png
#   rfbi plot-spectra results/suite-floor-spectra --where isolators.machine.mu=0.1 --damping 0.02 --out fs.png
name: suite-floor-spectra
description: floor spectra (2 %, 5 %) at floor N, the mat and the ground over 8 records scaled to ASCE 7, T_s 0.2 and 1.0 s
set:
  excitation.duration: 10.0     # as studies/suite.yaml
configurations: [fixed, rotor-structure-rfbi, rotor-rfbi-structure, rotor-rfbi-structure-rfbi]
suite:
  records: library
  scale: lsq
  target: asce7:sds=1.0,sd1=0.6,tl=8
  range: [0.1, 2.0]
  bounds: [0.25, 15.0]          # as studies/suite.yaml: the RSN1690 aftershock needs 9-12
spectra:
  periods: "0.02:5:60"          # 60 periods log-spaced from 0.02 to 5 s
  damping: [0.02, 0.05]
  locations: [ground, floor, mat]
sweep:
  grid:
    - building.period: [0.2, 1.0]
    - zip:                                                      # mu_R = mu_s
        isolators.machine.mu: [0.01, 0.05, 0.10, 0.15, 0.20]
        isolators.building.mu: [0.01, 0.05, 0.10, 0.15, 0.20]
