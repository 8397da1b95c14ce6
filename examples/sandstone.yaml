# The paper's sandstone (Miao et al., CJGE 2025(6), section 4 and table 14's lab row).
# Plain numbers would be read in each field's default unit (MPa, GPa, mm); units are written out here.
name: sandstone
lab:
  brazilian_tensile_strength: 5.99 MPa
  ucs: 64 MPa
  youngs_modulus: 9.195 GPa
  poisson_ratio: 0.226
  triaxial:                      # conventional triaxial peaks (used by the simulation check)
    - {confining: 1 MPa, peak: 71.89 MPa}
    - {confining: 6 MPa, peak: 95.45 MPa}
particles:                       # section 4 step 1: Rmin 0.2 mm, Rmax/Rmin 2
  rmin: 0.2 mm
  ratio: 2
options:
  mu: 1.7                        # step 4: the paper keeps mu = 1.7
  tables: paper                  # paper | yade | a folder of CSV tables
  profile: fast                  # simulation check: specimen profile (smoke | fast | paper)
  seed: 1
  tolerance: 10%                 # sigma_t, fc and E within 10% of the lab values
  max_iter: 2                    # adjusted sets after the candidates (each ~1-2 min at fast on 2 cores)
  strength_target: sigma_t       # sigma_cn from sigma_t (eq. 11), as the paper does
