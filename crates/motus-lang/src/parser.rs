//! Syntax and semantics of orders and queries.
//!
//! ```text
//! sentence := clause { ("," ["and" | "then"] | "and" | "then") clause }
//! clause   := query | order
//! order    := movement-verb [det] [side] part {qualifier} ["to" number ("degrees" | "radians")] {qualifier}
//!           | movement-noun "of" [det] [side] part ...           ("flexion of the elbow")
//!           | ("move" | "bring") [det] [side] part "to" ["the"] ["position"] number number number
//!             ["in" [det] (ground | body) ["frame"]]
//! query    := "what" "is" [det] [side] part "angle" "?"
//!           | "is" [det] [side] part movement-participle "?"
//! ```
//! "and" joins motions that run together, "then" starts the next step.

use crate::lexer::{tokenize, Spanned, Token};
use crate::vocabulary::{Movement, AMPLITUDE_WORDS, BODY_PARTS, FILLER_WORDS, MOVEMENT_WORDS, SPEED_WORDS};
use crate::LangError;

/// An order.
#[derive(Debug, Clone, PartialEq)]
pub enum Order {
    /// Move a joint in an anatomical direction.
    Articular {
        /// The movement.
        movement: Movement,
        /// Body part.
        part: String,
        /// Side, if said.
        side: Option<char>,
        /// Amplitude terms (fuzzy).
        amplitude: Vec<&'static str>,
        /// Speed terms (fuzzy).
        speed: Vec<&'static str>,
        /// An explicit angle (rad), if said.
        angle: Option<f64>,
    },
    /// Move a body point to a position in ground (m).
    Cartesian {
        /// Body part.
        part: String,
        /// Side, if said.
        side: Option<char>,
        /// Target (m).
        target: [f64; 3],
        /// The frame of the target: a body name, or `None` for ground.
        frame: Option<String>,
        /// Speed terms.
        speed: Vec<&'static str>,
    },
}

/// A question about the current state.
#[derive(Debug, Clone, PartialEq)]
pub enum Query {
    /// "what is the elbow angle?"
    Angle {
        /// Body part.
        part: String,
        /// Side.
        side: Option<char>,
    },
    /// "is the elbow flexed?"
    Is {
        /// Body part.
        part: String,
        /// Side.
        side: Option<char>,
        /// The movement asked about.
        movement: Movement,
    },
}

/// One clause and whether it starts a new step ("then").
#[derive(Debug, Clone, PartialEq)]
pub enum Clause {
    /// An order.
    Order(Order),
    /// A query.
    Query(Query),
}

/// A parsed sentence: steps run in sequence, the clauses of a step together.
#[derive(Debug, Clone, PartialEq)]
pub struct Sentence {
    /// Steps.
    pub steps: Vec<Vec<Clause>>,
}

fn known_words() -> Vec<&'static str> {
    let mut w: Vec<&str> = MOVEMENT_WORDS.iter().map(|(w, _)| *w).collect();
    w.extend(BODY_PARTS);
    w.extend(AMPLITUDE_WORDS.iter().map(|(w, _)| *w));
    w.extend(SPEED_WORDS.iter().map(|(w, _)| *w));
    w.extend(FILLER_WORDS);
    w.extend(["is", "what", "flexed", "move", "then"]);
    w
}

/// The known word closest to `word` (Jaro-Winkler similarity ≥ 0.8).
fn suggestion(word: &str) -> Option<&'static str> {
    known_words().into_iter().map(|k| (k, strsim::jaro_winkler(word, k))).filter(|(_, s)| *s >= 0.8).max_by(|a, b| a.1.total_cmp(&b.1)).map(|(k, _)| k)
}

fn movement(word: &str) -> Option<Movement> {
    MOVEMENT_WORDS.iter().find(|(w, _)| *w == word).map(|(_, m)| *m)
}

struct Cursor<'a> {
    text: &'a str,
    tokens: &'a [Spanned],
    pos: usize,
}

impl Cursor<'_> {
    fn word(&self) -> Option<&str> {
        match self.tokens.get(self.pos).map(|t| &t.token) {
            Some(Token::Word(w)) => Some(w.as_str()),
            _ => None,
        }
    }

    fn span(&self) -> (usize, usize) {
        self.tokens.get(self.pos).map_or((self.text.len(), self.text.len() + 1), |t| t.span)
    }

    fn error(&self, message: String) -> LangError {
        LangError::at(self.text, self.span(), message)
    }

    fn unknown(&self) -> LangError {
        match self.word() {
            Some(w) if known_words().contains(&w) => self.error(format!("'{w}' is not expected here")),
            Some(w) => match suggestion(w) {
                Some(s) => self.error(format!("unknown word '{w}'; did you mean '{s}'?")),
                None => self.error(format!("unknown word '{w}'")),
            },
            None => self.error("unexpected end or symbol here".into()),
        }
    }

    fn skip_determiners(&mut self) {
        while matches!(self.word(), Some("the" | "a" | "his" | "her" | "your" | "my" | "its" | "please")) {
            self.pos += 1;
        }
    }

    fn side(&mut self) -> Option<char> {
        match self.word() {
            Some("left") => {
                self.pos += 1;
                Some('l')
            }
            Some("right") => {
                self.pos += 1;
                Some('r')
            }
            _ => None,
        }
    }

    fn part(&mut self) -> Result<String, LangError> {
        self.skip_determiners();
        match self.word() {
            Some("upper") if self.tokens.get(self.pos + 1).is_some_and(|t| t.token == Token::Word("arm".into())) => {
                self.pos += 2;
                Ok("arm".into())
            }
            Some(w) if BODY_PARTS.contains(&w) => {
                let w = w.to_string();
                self.pos += 1;
                Ok(w)
            }
            Some(_) => Err(self.unknown()),
            None => Err(self.error("expected a body part (arm, elbow, wrist, knee, ...)".into())),
        }
    }

    fn number(&mut self) -> Result<f64, LangError> {
        match self.tokens.get(self.pos).map(|t| &t.token) {
            Some(Token::Number(x)) => {
                self.pos += 1;
                Ok(*x)
            }
            _ => Err(self.error("expected a number".into())),
        }
    }

    fn at_clause_end(&self) -> bool {
        matches!(self.tokens.get(self.pos).map(|t| &t.token), None | Some(Token::Comma | Token::Question)) || matches!(self.word(), Some("and" | "then"))
    }

    /// Qualifiers and an optional "to N degrees" until the clause ends.
    fn modifiers(&mut self, amplitude: &mut Vec<&'static str>, speed: &mut Vec<&'static str>, angle: &mut Option<f64>) -> Result<(), LangError> {
        while !self.at_clause_end() {
            let w = self.word().map(str::to_string);
            match w.as_deref() {
                Some(w) if AMPLITUDE_WORDS.iter().any(|(a, _)| *a == w) => {
                    amplitude.push(AMPLITUDE_WORDS.iter().find(|(a, _)| *a == w).map_or("moderately", |(_, t)| *t));
                    self.pos += 1;
                }
                Some(w) if SPEED_WORDS.iter().any(|(a, _)| *a == w) => {
                    speed.push(SPEED_WORDS.iter().find(|(a, _)| *a == w).map_or("normally", |(_, t)| *t));
                    self.pos += 1;
                }
                Some("to" | "by") => {
                    self.pos += 1;
                    let x = self.number()?;
                    let unit = self.word().map(str::to_string);
                    *angle = Some(match unit.as_deref() {
                        Some("radians" | "rad") => {
                            self.pos += 1;
                            x
                        }
                        Some("degrees" | "degree" | "deg") => {
                            self.pos += 1;
                            x.to_radians()
                        }
                        _ => x.to_radians(),
                    });
                }
                _ => return Err(self.unknown()),
            }
        }
        Ok(())
    }

    fn clause(&mut self) -> Result<Clause, LangError> {
        self.skip_determiners();
        let Some(first) = self.word().map(str::to_string) else { return Err(self.error("expected an order or a question".into())) };
        match first.as_str() {
            "what" | "how" => {
                self.pos += 1;
                while matches!(self.word(), Some("is" | "much")) {
                    self.pos += 1;
                }
                self.skip_determiners();
                let side = self.side();
                let part = self.part()?;
                if matches!(self.word(), Some("angle" | "flexion" | "position")) {
                    self.pos += 1;
                }
                Ok(Clause::Query(Query::Angle { part, side }))
            }
            "is" => {
                self.pos += 1;
                self.skip_determiners();
                let side = self.side();
                let part = self.part()?;
                let Some(m) = self.word().and_then(movement) else { return Err(self.error("expected a state such as flexed, abducted, raised".into())) };
                self.pos += 1;
                Ok(Clause::Query(Query::Is { part, side, movement: m }))
            }
            "move" | "bring" | "place" | "put" => {
                self.pos += 1;
                self.skip_determiners();
                let side = self.side();
                let part = self.part()?;
                if self.word() != Some("to") {
                    return Err(self.error("expected 'to' and a position x y z (m)".into()));
                }
                self.pos += 1;
                self.skip_determiners();
                if matches!(self.word(), Some("position" | "point")) {
                    self.pos += 1;
                }
                let target = [self.number()?, self.number()?, self.number()?];
                let mut frame = None;
                if self.word() == Some("in") {
                    self.pos += 1;
                    self.skip_determiners();
                    let Some(name) = self.word().map(str::to_string) else { return Err(self.error("expected a frame: ground or a body name".into())) };
                    self.pos += 1;
                    if self.word() == Some("frame") {
                        self.pos += 1;
                    }
                    if !matches!(name.as_str(), "ground" | "world" | "laboratory" | "lab") {
                        frame = Some(name);
                    }
                }
                let mut speed = vec![];
                let (mut amplitude, mut angle) = (vec![], None);
                self.modifiers(&mut amplitude, &mut speed, &mut angle)?;
                Ok(Clause::Order(Order::Cartesian { part, side, target, frame, speed }))
            }
            _ => {
                let (mut amplitude, mut speed, mut angle) = (vec![], vec![], None);
                self.modifiers_before(&mut amplitude, &mut speed);
                let mut m = self.word().and_then(movement);
                let mut rotation_hint = None;
                if matches!(self.word(), Some("rotate" | "turn")) {
                    self.pos += 1;
                    rotation_hint = Some(Movement::InternalRotation);
                    m = None;
                } else if m.is_some() {
                    self.pos += 1;
                } else if matches!(self.word(), Some("internal" | "external")) {
                    let internal = self.word() == Some("internal");
                    self.pos += 1;
                    if self.word() != Some("rotation") {
                        return Err(self.error("expected 'rotation'".into()));
                    }
                    self.pos += 1;
                    m = Some(if internal { Movement::InternalRotation } else { Movement::ExternalRotation });
                } else {
                    return Err(self.unknown());
                }
                if self.word() == Some("of") {
                    self.pos += 1;
                }
                self.skip_determiners();
                let side = self.side();
                let part = self.part()?;
                if rotation_hint.is_some() {
                    m = Some(match self.word() {
                        Some("internally" | "inward" | "inwards") => Movement::InternalRotation,
                        Some("externally" | "outward" | "outwards") => Movement::ExternalRotation,
                        _ => return Err(self.error("say 'internally' or 'externally'".into())),
                    });
                    self.pos += 1;
                }
                self.modifiers(&mut amplitude, &mut speed, &mut angle)?;
                let movement = m.unwrap_or(Movement::Flexion);
                Ok(Clause::Order(Order::Articular { movement, part, side, amplitude, speed, angle }))
            }
        }
    }

    fn modifiers_before(&mut self, amplitude: &mut Vec<&'static str>, speed: &mut Vec<&'static str>) {
        while let Some(w) = self.word() {
            if let Some((_, t)) = AMPLITUDE_WORDS.iter().find(|(a, _)| *a == w) {
                amplitude.push(t);
            } else if let Some((_, t)) = SPEED_WORDS.iter().find(|(a, _)| *a == w) {
                speed.push(t);
            } else {
                break;
            }
            self.pos += 1;
        }
    }
}

/// The longest input accepted (bytes).
pub const MAX_INPUT: usize = 4096;

/// Parses `text` into steps of clauses.
pub fn parse(text: &str) -> Result<Sentence, LangError> {
    if text.len() > MAX_INPUT {
        let cut = (0..=64).rev().find(|&k| text.is_char_boundary(k)).unwrap_or(0);
        return Err(LangError::at(&text[..cut], (0, cut), format!("the orders are {} bytes long; at most {MAX_INPUT} are read at once", text.len())));
    }
    let tokens = tokenize(text)?;
    if tokens.is_empty() {
        return Err(LangError::at(text, (0, 0), "empty order"));
    }
    let mut c = Cursor { text, tokens: &tokens, pos: 0 };
    let mut steps = vec![vec![]];
    loop {
        let clause = c.clause()?;
        if let Some(s) = steps.last_mut() {
            s.push(clause);
        }
        let mut then = false;
        let mut separated = false;
        loop {
            match c.tokens.get(c.pos).map(|t| &t.token) {
                Some(Token::Comma | Token::Question) => {
                    separated = true;
                    c.pos += 1;
                }
                Some(Token::Word(w)) if w == "and" => {
                    separated = true;
                    c.pos += 1;
                }
                Some(Token::Word(w)) if w == "then" => {
                    separated = true;
                    then = true;
                    c.pos += 1;
                }
                _ => break,
            }
        }
        if c.pos >= c.tokens.len() {
            break;
        }
        if !separated {
            return Err(c.unknown());
        }
        if then {
            steps.push(vec![]);
        }
    }
    Ok(Sentence { steps })
}
