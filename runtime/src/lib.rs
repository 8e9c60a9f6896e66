//! `pdac-runtime` will hold, without `std` and without allocation, the traits that emitted robot
//! code implements (full and reduced models, impact maps) and the PDAC controller that is generic
//! over them: desired joint velocities (paper Eqs. 13-16), the PDAC constant (Eq. 40), step-length
//! stabilisation (Eqs. 47-48), the lateral CIPM and the sagittal-lateral coupling (Eqs. 50-77).
//!
//! Nothing is here yet: the emitted traits arrive with issue 3, the controller with issue 4.
#![no_std]
