//! Discrete gusts of the "1 - cos" shape (MIL-F-8785C §3.7.2.2).

use core::f64::consts::TAU;

use nalgebra::Vector3;

use super::WindError;

/// How many gusts a [`Gusts`] list holds.
pub const MAX_GUSTS: usize = 8;

/// One discrete gust, world frame:
///
/// ```text
/// v(t) = peak/2 · (1 - cos(2π (t - start) / duration))   for start ≤ t ≤ start + duration
/// v(t) = 0                                               elsewhere
/// ```
///
/// so it rises from zero to `peak` at the middle of the gust and falls back
/// to zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gust {
    /// Start time t0, s (simulation time, finite).
    pub start: f64,
    /// Duration, s, > 0. MIL-F-8785C uses gust lengths of a few to a few
    /// hundred metres; at 5 m/s that is about 0.5 s to 20 s.
    pub duration: f64,
    /// Peak velocity, reached at `start + duration / 2`, world frame, m/s.
    pub peak: Vector3<f64>,
}

impl Gust {
    /// Gust velocity at time `t`, s, world frame, m/s.
    pub fn velocity(&self, t: f64) -> Vector3<f64> {
        let phase = (t - self.start) / self.duration;
        if (0.0..=1.0).contains(&phase) {
            self.peak * (0.5 * (1.0 - libm::cos(TAU * phase)))
        } else {
            Vector3::zeros()
        }
    }

    /// Checks that `start` and `peak` are finite and `duration` is positive.
    /// `index` (the gust's place in its list) goes into the error.
    pub fn validate(&self, index: usize) -> Result<(), WindError> {
        let bad = |field, value, rule| {
            Err(WindError::InvalidGust {
                index,
                field,
                value,
                rule,
            })
        };
        if !self.start.is_finite() {
            return bad("start", self.start, "finite");
        }
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return bad("duration", self.duration, "finite and positive");
        }
        for (field, value) in ["peak.x", "peak.y", "peak.z"]
            .into_iter()
            .zip(self.peak.iter())
        {
            if !value.is_finite() {
                return bad(field, *value, "finite");
            }
        }
        Ok(())
    }
}

/// A fixed-capacity list of up to [`MAX_GUSTS`] gusts (no heap). Their
/// velocities add.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gusts {
    items: [Gust; MAX_GUSTS],
    len: usize,
}

impl Gusts {
    /// No gusts.
    pub const EMPTY: Self = Self {
        items: [Gust {
            start: 0.0,
            duration: 1.0,
            peak: Vector3::new(0.0, 0.0, 0.0),
        }; MAX_GUSTS],
        len: 0,
    };

    /// Appends a gust after validating it. Fails with
    /// [`WindError::TooManyGusts`] when the list already holds
    /// [`MAX_GUSTS`], or [`WindError::InvalidGust`].
    pub fn push(&mut self, gust: Gust) -> Result<(), WindError> {
        if self.len == MAX_GUSTS {
            return Err(WindError::TooManyGusts {
                capacity: MAX_GUSTS,
            });
        }
        gust.validate(self.len)?;
        self.items[self.len] = gust;
        self.len += 1;
        Ok(())
    }

    /// The gusts, in the order they were added.
    pub fn as_slice(&self) -> &[Gust] {
        &self.items[..self.len]
    }

    /// How many gusts the list holds.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when the list holds no gust.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Sum of the gust velocities at time `t`, s, world frame, m/s.
    pub fn velocity(&self, t: f64) -> Vector3<f64> {
        self.as_slice()
            .iter()
            .fold(Vector3::zeros(), |sum, g| sum + g.velocity(t))
    }

    /// Validates every gust (see [`Gust::validate`]).
    pub fn validate(&self) -> Result<(), WindError> {
        self.as_slice()
            .iter()
            .enumerate()
            .try_for_each(|(i, g)| g.validate(i))
    }
}

impl Default for Gusts {
    /// [`Gusts::EMPTY`].
    fn default() -> Self {
        Self::EMPTY
    }
}

impl TryFrom<&[Gust]> for Gusts {
    type Error = WindError;

    /// Validates and copies up to [`MAX_GUSTS`] gusts.
    fn try_from(gusts: &[Gust]) -> Result<Self, WindError> {
        let mut list = Self::EMPTY;
        for g in gusts {
            list.push(*g)?;
        }
        Ok(list)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gust() -> Gust {
        Gust {
            start: 2.0,
            duration: 4.0,
            peak: Vector3::new(3.0, -2.0, 1.0),
        }
    }

    #[test]
    fn gust_follows_one_minus_cos_shape() {
        let g = gust();
        for k in 0..=40 {
            let t = 2.0 + 0.1 * f64::from(k);
            let f = 0.5 * (1.0 - (TAU * (t - 2.0) / 4.0).cos());
            assert!((g.velocity(t) - g.peak * f).norm() < 1e-12, "t = {t}");
        }
    }

    #[test]
    fn gust_peaks_at_the_middle() {
        let g = gust();
        assert!((g.velocity(4.0) - g.peak).norm() < 1e-15);
        assert!((g.velocity(3.0) - g.peak * 0.5).norm() < 1e-12);
        assert!((g.velocity(5.0) - g.peak * 0.5).norm() < 1e-12);
    }

    #[test]
    fn gust_is_zero_outside_its_interval() {
        let g = gust();
        for t in [-1.0, 0.0, 1.999, 6.001, 10.0] {
            assert_eq!(g.velocity(t), Vector3::zeros(), "t = {t}");
        }
        assert!(g.velocity(2.0).norm() < 1e-15);
        assert!(g.velocity(6.0).norm() < 1e-15);
    }

    #[test]
    fn gusts_add() {
        let mut list = Gusts::EMPTY;
        list.push(gust()).unwrap();
        list.push(Gust {
            start: 3.0,
            ..gust()
        })
        .unwrap();
        let t = 4.5;
        let expected = gust().velocity(t)
            + Gust {
                start: 3.0,
                ..gust()
            }
            .velocity(t);
        assert_eq!(list.velocity(t), expected);
    }

    #[test]
    fn more_than_max_gusts_is_an_error() {
        let mut list = Gusts::EMPTY;
        for _ in 0..MAX_GUSTS {
            list.push(gust()).unwrap();
        }
        assert_eq!(
            list.push(gust()),
            Err(WindError::TooManyGusts {
                capacity: MAX_GUSTS
            })
        );
        assert_eq!(list.len(), MAX_GUSTS);
    }

    #[test]
    fn invalid_gust_error_names_index_and_field() {
        let mut list = Gusts::EMPTY;
        list.push(gust()).unwrap();
        let e = list
            .push(Gust {
                duration: 0.0,
                ..gust()
            })
            .unwrap_err();
        assert!(matches!(
            e,
            WindError::InvalidGust {
                index: 1,
                field: "duration",
                ..
            }
        ));
        assert!(std::format!("{e}").contains("gusts[1].duration"));
        let e = Gust {
            peak: Vector3::new(0.0, f64::INFINITY, 0.0),
            ..gust()
        }
        .validate(0)
        .unwrap_err();
        assert!(matches!(
            e,
            WindError::InvalidGust {
                field: "peak.y",
                ..
            }
        ));
    }
}
