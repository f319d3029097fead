//! Positional arguments of one request and their checking (RI spec 3.2 Appendix C, the RIB
//! binding of each request): numbers, strings, arrays, "scalars or one bracketed array", then
//! the trailing parameter list.

use std::iter::Peekable;
use std::vec::IntoIter;

use crate::error::{ErrorKind, RibError};
use crate::location::Location;
use crate::params::{RawParam, RawValue};
use crate::target::Handle;

/// An argument as written.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum ArgValue {
    /// A number (`int` when written as an integer).
    Num(f64, bool),
    /// A string.
    Str(String),
    /// A bracketed array of numbers (an empty array is an empty number array); `bool` when all
    /// are integers.
    Nums(Vec<f64>, bool),
    /// A bracketed array of strings.
    Strs(Vec<String>),
}

/// An argument and where it starts.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Arg {
    pub value: ArgValue,
    pub loc: Location,
}

fn describe(v: &ArgValue) -> String {
    match v {
        ArgValue::Num(x, _) => format!("number {x}"),
        ArgValue::Str(s) => format!("string \"{}\"", crate::lexer::truncate(s, 30)),
        ArgValue::Nums(v, _) => format!("an array of {} numbers", v.len()),
        ArgValue::Strs(v) => format!("an array of {} strings", v.len()),
    }
}

/// The arguments of one request, consumed in order.
pub(crate) struct Args {
    req: &'static str,
    loc: Location,
    items: Peekable<IntoIter<Arg>>,
}

impl Args {
    pub fn new(req: &'static str, loc: Location, items: Vec<Arg>) -> Self {
        Args {
            req,
            loc,
            items: items.into_iter().peekable(),
        }
    }

    fn err(&self, loc: &Location, msg: String) -> RibError {
        RibError::new(ErrorKind::Arguments, loc.clone(), format!("{}: {msg}", self.req))
    }

    fn next(&mut self, what: &str) -> Result<Arg, RibError> {
        match self.items.next() {
            Some(a) => Ok(a),
            None => Err(self.err(&self.loc.clone(), format!("missing {what}"))),
        }
    }

    fn wrong(&self, a: &Arg, what: &str) -> RibError {
        self.err(&a.loc, format!("expected {what}, found {}", describe(&a.value)))
    }

    /// True when another positional argument (not a string, i.e. not a parameter name) follows.
    pub fn next_is_number(&mut self) -> bool {
        matches!(
            self.items.peek(),
            Some(Arg {
                value: ArgValue::Num(..) | ArgValue::Nums(..),
                ..
            })
        )
    }

    /// True when a bracketed string array follows.
    pub fn next_is_string_array(&mut self) -> bool {
        matches!(
            self.items.peek(),
            Some(Arg {
                value: ArgValue::Strs(..),
                ..
            })
        )
    }

    /// True when no arguments are left.
    pub fn is_empty(&mut self) -> bool {
        self.items.peek().is_none()
    }

    /// One number (a one-element array is accepted too).
    pub fn float(&mut self, what: &str) -> Result<f32, RibError> {
        let a = self.next(what)?;
        match &a.value {
            ArgValue::Num(x, _) => Ok(*x as f32),
            ArgValue::Nums(v, _) if v.len() == 1 => Ok(v[0] as f32),
            _ => Err(self.wrong(&a, what)),
        }
    }

    /// One integer (an integral real or a one-element array is accepted too).
    pub fn int(&mut self, what: &str) -> Result<i32, RibError> {
        let a = self.next(what)?;
        let x = match &a.value {
            ArgValue::Num(x, _) => *x,
            ArgValue::Nums(v, _) if v.len() == 1 => v[0],
            _ => return Err(self.wrong(&a, what)),
        };
        if x.fract() != 0.0 || x < i32::MIN as f64 || x > i32::MAX as f64 {
            return Err(self.err(&a.loc, format!("expected {what} (an integer), found {x}")));
        }
        Ok(x as i32)
    }

    /// One string (a one-element string array is accepted too).
    pub fn string(&mut self, what: &str) -> Result<String, RibError> {
        let a = self.next(what)?;
        match a.value {
            ArgValue::Str(s) => Ok(s),
            ArgValue::Strs(mut v) if v.len() == 1 => Ok(v.pop().unwrap_or_default()),
            _ => Err(self.wrong(&a, what)),
        }
    }

    /// One of the words in `choices`.
    pub fn choice(&mut self, what: &str, choices: &[&str]) -> Result<String, RibError> {
        let loc = self
            .items
            .peek()
            .map(|a| a.loc.clone())
            .unwrap_or_else(|| self.loc.clone());
        let s = self.string(what)?;
        if choices.contains(&s.as_str()) {
            Ok(s)
        } else {
            let list = choices
                .iter()
                .map(|c| format!("\"{c}\""))
                .collect::<Vec<_>>()
                .join(", ");
            Err(self.err(&loc, format!("{what} must be one of {list}, found \"{s}\"")))
        }
    }

    /// A handle: an integer or a string.
    pub fn handle(&mut self, what: &str) -> Result<Handle, RibError> {
        match self.items.peek().map(|a| &a.value) {
            Some(ArgValue::Str(_) | ArgValue::Strs(_)) => Ok(Handle::Name(self.string(what)?)),
            _ => Ok(Handle::Int(self.int(what)?)),
        }
    }

    /// `N` numbers: `N` scalars, or one bracketed array of exactly `N`.
    pub fn floats_n<const N: usize>(&mut self, what: &str) -> Result<[f32; N], RibError> {
        let mut out = [0.0f32; N];
        if let Some(Arg {
            value: ArgValue::Nums(..),
            ..
        }) = self.items.peek()
        {
            let a = self.next(what)?;
            let ArgValue::Nums(v, _) = &a.value else {
                unreachable!()
            };
            if v.len() != N {
                return Err(self.err(
                    &a.loc,
                    format!("expected {what}: {N} numbers, found {}", describe(&a.value)),
                ));
            }
            for (o, x) in out.iter_mut().zip(v) {
                *o = *x as f32;
            }
            return Ok(out);
        }
        for (i, o) in out.iter_mut().enumerate() {
            match self.items.peek() {
                Some(Arg {
                    value: ArgValue::Num(x, _),
                    ..
                }) => {
                    *o = *x as f32;
                    self.items.next();
                }
                Some(a) => {
                    let a = a.clone();
                    return Err(self.err(
                        &a.loc,
                        format!(
                            "expected {what}: {N} numbers, found {i} then {}",
                            describe(&a.value)
                        ),
                    ));
                }
                None => {
                    return Err(self.err(
                        &self.loc.clone(),
                        format!("expected {what}: {N} numbers, found {i}"),
                    ))
                }
            }
        }
        Ok(out)
    }

    /// A bracketed array of numbers (a single number is taken as an array of one).
    pub fn float_array(&mut self, what: &str) -> Result<Vec<f32>, RibError> {
        let a = self.next(what)?;
        match &a.value {
            ArgValue::Nums(v, _) => Ok(v.iter().map(|&x| x as f32).collect()),
            ArgValue::Num(x, _) => Ok(vec![*x as f32]),
            _ => Err(self.wrong(&a, what)),
        }
    }

    /// A bracketed array of integers (a single integer is taken as an array of one).
    pub fn int_array(&mut self, what: &str) -> Result<Vec<i32>, RibError> {
        let a = self.next(what)?;
        let (v, int) = match &a.value {
            ArgValue::Nums(v, int) => (v.as_slice(), *int),
            ArgValue::Num(x, int) => (std::slice::from_ref(x), *int),
            _ => return Err(self.wrong(&a, what)),
        };
        if !int {
            return Err(self.err(&a.loc, format!("expected {what}: integers, found reals")));
        }
        Ok(v.iter().map(|&x| x as i32).collect())
    }

    /// A bracketed array of strings (a single string, or an empty array, accepted too).
    pub fn string_array(&mut self, what: &str) -> Result<Vec<String>, RibError> {
        let a = self.next(what)?;
        match a.value {
            ArgValue::Strs(v) => Ok(v),
            ArgValue::Str(s) => Ok(vec![s]),
            ArgValue::Nums(ref v, _) if v.is_empty() => Ok(Vec::new()),
            _ => Err(self.wrong(&a, what)),
        }
    }

    /// No arguments may remain.
    pub fn done(mut self) -> Result<(), RibError> {
        match self.items.next() {
            None => Ok(()),
            Some(a) => Err(self.err(
                &a.loc,
                format!("unexpected extra argument: {}", describe(&a.value)),
            )),
        }
    }

    /// The rest: a parameter list of `"token" value` pairs.
    pub fn params(self) -> Result<Vec<RawParam>, RibError> {
        let req = self.req;
        let mut out = Vec::new();
        let mut items = self.items;
        while let Some(name) = items.next() {
            let token = match name.value {
                ArgValue::Str(s) => s,
                other => {
                    return Err(RibError::new(
                        ErrorKind::Params,
                        name.loc,
                        format!(
                            "{req}: expected a parameter name (a string), found {}",
                            describe(&other)
                        ),
                    ))
                }
            };
            let value = match items.next() {
                Some(Arg {
                    value: ArgValue::Num(x, int),
                    ..
                }) => RawValue::Numbers {
                    values: vec![x],
                    all_int: int,
                },
                Some(Arg {
                    value: ArgValue::Nums(values, all_int),
                    ..
                }) => RawValue::Numbers { values, all_int },
                Some(Arg {
                    value: ArgValue::Str(s),
                    ..
                }) => RawValue::Strings(vec![s]),
                Some(Arg {
                    value: ArgValue::Strs(v),
                    ..
                }) => RawValue::Strings(v),
                None => {
                    return Err(RibError::new(
                        ErrorKind::Params,
                        name.loc,
                        format!("{req}: parameter \"{token}\" has no value"),
                    ))
                }
            };
            out.push(RawParam {
                token,
                loc: name.loc,
                value,
            });
        }
        Ok(out)
    }
}
