//! Syntax and semantics of orders and queries.
//!
//! ```text
//! sentence  := clause { ("," ["and" | "then"] | "and" | "then") clause }
//! clause    := query | order | "and" [det] [side] part          (the previous movement again)
//! order     := movement-verb [det] limb {qualifier} [("to" | "by") number [angle-unit]] {qualifier}
//!            | movement-noun "of" [det] limb ...                   ("flexion of the elbow")
//!            | ("move" | "bring") [det] limb "to" ["the"] ["position"] position ["in" [det] frame ["frame"]]
//!            | ("move" | "bring") [det] limb number length-unit direction   ("move the hand 10 cm up")
//! limb      := [side | "both"] part | "it"
//! position  := number [","] number [","] number [length-unit]
//! qualifier := ["very"] (amplitude | speed) | "a little" | "and" qualifier
//! query     := "what" "is" [det] limb "angle" "?" | "where" "is" [det] limb "?"
//!            | "is" [det] limb movement-participle "?"
//! ```
//! "and" joins motions that run together, "then" starts the next step. "both" stands for the
//! left and the right side; "it" for the limb the previous order moved (resolved by the
//! caller, see [`Sentence::resolve_pronouns`]).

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
        /// An explicit angle, if said: "to N" (of this movement from neutral) or "by N".
        angle: Option<Amount>,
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
    /// Move a body point by a distance in an anatomical direction of the lab (m).
    Shift {
        /// Body part.
        part: String,
        /// Side, if said.
        side: Option<char>,
        /// Distance (m).
        distance: f64,
        /// Direction.
        direction: Direction,
        /// Speed terms.
        speed: Vec<&'static str>,
    },
}

/// An explicit angle of an articular order (rad, or m for a translation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Amount {
    /// This much of the movement from neutral (the coordinate's zero).
    To(f64),
    /// This much more of the movement from where the joint is.
    By(f64),
}

/// A direction in the lab's anatomical frame (anterior +x, superior against gravity).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Against gravity.
    Up,
    /// With gravity.
    Down,
    /// Anterior.
    Forward,
    /// Posterior.
    Backward,
    /// The body's left.
    Left,
    /// The body's right.
    Right,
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
    /// "where is the hand?"
    Position {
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

impl Sentence {
    /// Replaces "it" by the limb named last before it, starting from `previous` (the limb
    /// of the previous order, if any); returns the last limb named, or the error for an "it"
    /// with nothing to stand for.
    pub fn resolve_pronouns(&mut self, mut previous: Option<(String, Option<char>)>, text: &str) -> Result<Option<(String, Option<char>)>, LangError> {
        for clause in self.steps.iter_mut().flatten() {
            let (part, side) = match clause {
                Clause::Order(Order::Articular { part, side, .. } | Order::Cartesian { part, side, .. } | Order::Shift { part, side, .. }) => (part, side),
                Clause::Query(Query::Angle { part, side } | Query::Position { part, side } | Query::Is { part, side, .. }) => (part, side),
            };
            if part == "it" {
                let Some((p, s)) = &previous else {
                    let at = text.find(" it").map_or((0, text.len()), |k| (k + 1, k + 3));
                    return Err(LangError::at(text, at, "'it': no limb was named before; say which (the arm, the elbow, the knee, ...)"));
                };
                *part = p.clone();
                *side = *s;
            }
            previous = Some((part.clone(), *side));
        }
        Ok(previous)
    }
}

/// Words of other languages' orders, to tell people that only English is understood.
const FOREIGN_WORDS: &[&str] = &["fléchir", "flechir", "fléchis", "lève", "lever", "coude", "bras", "genou", "épaule", "beugen", "beuge", "arm", "ellbogen", "knie", "heben", "doblar", "codo", "brazo", "rodilla", "levantar", "piegare", "gomito", "braccio", "ginocchio", "le", "la", "les", "el", "der", "die", "das", "il"];

fn known_words() -> Vec<&'static str> {
    let mut w = content_words();
    w.extend(FILLER_WORDS);
    w.extend(["is", "what", "where", "flexed", "move", "then", "very", "little", "both", "it", "cm", "mm", "m", "forward", "forwards", "backward", "backwards", "back", "rotate", "turn"]);
    w
}

/// The words worth suggesting: movements, body parts and qualifiers.
fn content_words() -> Vec<&'static str> {
    let mut w: Vec<&str> = MOVEMENT_WORDS.iter().map(|(w, _)| *w).collect();
    w.extend(BODY_PARTS);
    w.extend(AMPLITUDE_WORDS.iter().map(|(w, _)| *w));
    w.extend(SPEED_WORDS.iter().map(|(w, _)| *w));
    w
}

/// The movement word, body part or qualifier closest to `word` (Jaro-Winkler similarity ≥
/// 0.85, words of four letters or more): a misspelling, not any word that shares letters.
fn suggestion(word: &str) -> Option<&'static str> {
    if word.chars().count() < 3 {
        return None;
    }
    content_words().into_iter().map(|k| (k, strsim::jaro_winkler(word, k))).filter(|(k, s)| *s >= 0.85 && k.len() >= 4).max_by(|a, b| a.1.total_cmp(&b.1)).map(|(k, _)| k)
}

/// "very" before a qualifier: Zadeh's concentration of its term.
pub const VERY: &[(&str, &str)] = &[("slightly", "very slightly"), ("moderately", "very moderately"), ("strongly", "very strongly"), ("completely", "completely"), ("slowly", "very slowly"), ("normally", "normally"), ("rapidly", "very rapidly")];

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
        let words: Vec<&str> = self.tokens.iter().filter_map(|t| if let Token::Word(w) = &t.token { Some(w.as_str()) } else { None }).collect();
        let english = words.iter().filter(|w| known_words().contains(w) && !FOREIGN_WORDS.contains(w)).count();
        let foreign = words.iter().filter(|w| FOREIGN_WORDS.contains(w) || !w.is_ascii()).count();
        if foreign > 0 && (english == 0 || foreign * 2 > words.len()) {
            return self.error("only English orders are understood, e.g. 'flex the elbow to 90 degrees' or 'raise the arm slowly'".into());
        }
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
            Some("both") => {
                self.pos += 1;
                Some('b')
            }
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
            Some(w) if w.len() > 1 && w.ends_with('s') && BODY_PARTS.contains(&&w[..w.len() - 1]) => {
                let w = w[..w.len() - 1].to_string();
                self.pos += 1;
                Ok(w)
            }
            Some("knees") => {
                self.pos += 1;
                Ok("knee".into())
            }
            Some("it" | "them") => {
                self.pos += 1;
                Ok("it".into())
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
        let qualifier_follows = self.word() == Some("and") && self.word_at(self.pos + 1).is_some_and(|w| is_qualifier(w) || w == "very");
        matches!(self.tokens.get(self.pos).map(|t| &t.token), None | Some(Token::Comma | Token::Question)) || (matches!(self.word(), Some("and" | "then")) && !qualifier_follows)
    }

    fn word_at(&self, k: usize) -> Option<&str> {
        match self.tokens.get(k).map(|t| &t.token) {
            Some(Token::Word(w)) => Some(w.as_str()),
            _ => None,
        }
    }

    /// A qualifier at the cursor ("rapidly", "very slowly", "a little"), consumed.
    fn qualifier(&mut self, amplitude: &mut Vec<&'static str>, speed: &mut Vec<&'static str>) -> bool {
        let very = self.word() == Some("very") && self.word_at(self.pos + 1).is_some_and(is_qualifier);
        let at = if very { self.pos + 1 } else { self.pos };
        let hedge = |term: &'static str| if very { VERY.iter().find(|(t, _)| *t == term).map_or(term, |(_, v)| *v) } else { term };
        if self.word_at(at) == Some("a") && self.word_at(at + 1) == Some("little") {
            amplitude.push("slightly");
            self.pos = at + 2;
            return true;
        }
        match self.word_at(at) {
            Some(w) if AMPLITUDE_WORDS.iter().any(|(a, _)| *a == w) => {
                amplitude.push(hedge(AMPLITUDE_WORDS.iter().find(|(a, _)| *a == w).map_or("moderately", |(_, t)| *t)));
            }
            Some(w) if SPEED_WORDS.iter().any(|(a, _)| *a == w) => {
                speed.push(hedge(SPEED_WORDS.iter().find(|(a, _)| *a == w).map_or("normally", |(_, t)| *t)));
            }
            _ => return false,
        }
        self.pos = at + 1;
        true
    }

    /// A length with an optional unit (m, cm, mm), in metres.
    fn length(&mut self) -> Result<f64, LangError> {
        let x = self.number()?;
        let scale = match self.word() {
            Some("m" | "metre" | "metres" | "meter" | "meters") => 1.0,
            Some("cm" | "centimetre" | "centimetres" | "centimeter" | "centimeters") => 0.01,
            Some("mm" | "millimetre" | "millimetres" | "millimeter" | "millimeters") => 0.001,
            _ => return Ok(x),
        };
        self.pos += 1;
        Ok(x * scale)
    }

    /// Qualifiers and an optional "to N degrees" or "by N degrees" until the clause ends.
    fn modifiers(&mut self, amplitude: &mut Vec<&'static str>, speed: &mut Vec<&'static str>, angle: &mut Option<Amount>) -> Result<(), LangError> {
        while !self.at_clause_end() {
            if self.word() == Some("and") {
                self.pos += 1;
                continue;
            }
            if self.qualifier(amplitude, speed) {
                continue;
            }
            let w = self.word().map(str::to_string);
            match w.as_deref() {
                Some(how @ ("to" | "by")) => {
                    let relative = how == "by";
                    self.pos += 1;
                    if angle.is_some() {
                        return Err(self.error("one angle per movement: 'to N degrees' or 'by N degrees'".into()));
                    }
                    let x = self.number()?;
                    if !x.is_finite() || x.abs() > 1e4 {
                        return Err(LangError::at(self.text, self.tokens[self.pos - 1].span, format!("{x} is not an angle people move by (degrees)")));
                    }
                    let unit = self.word().map(str::to_string);
                    let value = match unit.as_deref() {
                        Some("radians" | "rad") => {
                            self.pos += 1;
                            x
                        }
                        Some("degrees" | "degree" | "deg") => {
                            self.pos += 1;
                            x.to_radians()
                        }
                        _ => x.to_radians(),
                    };
                    *angle = Some(if relative { Amount::By(value) } else { Amount::To(value) });
                }
                _ => return Err(self.unknown()),
            }
        }
        Ok(())
    }

    /// One clause; "both" gives one clause per side.
    fn clause(&mut self) -> Result<Vec<Clause>, LangError> {
        let clause = self.single_clause()?;
        Ok(match clause {
            Clause::Order(Order::Articular { movement, part, side: Some('b'), amplitude, speed, angle }) => ['l', 'r']
                .into_iter()
                .map(|s| Clause::Order(Order::Articular { movement, part: part.clone(), side: Some(s), amplitude: amplitude.clone(), speed: speed.clone(), angle }))
                .collect(),
            Clause::Order(Order::Cartesian { side: Some('b'), .. } | Order::Shift { side: Some('b'), .. })
            | Clause::Query(Query::Angle { side: Some('b'), .. } | Query::Position { side: Some('b'), .. } | Query::Is { side: Some('b'), .. }) => {
                return Err(LangError::at(self.text, (0, self.text.len()), "'both' goes with a movement of two limbs (flex both knees), not with positions or questions"));
            }
            other => vec![other],
        })
    }

    fn single_clause(&mut self) -> Result<Clause, LangError> {
        self.skip_determiners();
        let Some(first) = self.word().map(str::to_string) else { return Err(self.error("expected an order or a question".into())) };
        match first.as_str() {
            "where" => {
                self.pos += 1;
                while matches!(self.word(), Some("is" | "are")) {
                    self.pos += 1;
                }
                self.skip_determiners();
                let side = self.side();
                let part = self.part()?;
                Ok(Clause::Query(Query::Position { part, side }))
            }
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
                if matches!(self.tokens.get(self.pos).map(|t| &t.token), Some(Token::Number(_))) {
                    let distance = self.length()?;
                    let direction = match self.word() {
                        Some("up" | "upward" | "upwards") => Direction::Up,
                        Some("down" | "downward" | "downwards") => Direction::Down,
                        Some("forward" | "forwards" | "anteriorly" | "ahead") => Direction::Forward,
                        Some("backward" | "backwards" | "back" | "posteriorly") => Direction::Backward,
                        Some("left") => Direction::Left,
                        Some("right") => Direction::Right,
                        _ => return Err(self.error("expected a direction: up, down, forward, backward, left or right".into())),
                    };
                    self.pos += 1;
                    let mut speed = vec![];
                    let (mut amplitude, mut angle) = (vec![], None);
                    self.modifiers(&mut amplitude, &mut speed, &mut angle)?;
                    return Ok(Clause::Order(Order::Shift { part, side, distance, direction, speed }));
                }
                if self.word() != Some("to") {
                    return Err(self.error("expected 'to' and a position x y z (m), or a distance and a direction (10 cm up)".into()));
                }
                self.pos += 1;
                self.skip_determiners();
                if matches!(self.word(), Some("position" | "point")) {
                    self.pos += 1;
                }
                let mut target = [0.0; 3];
                for (k, x) in target.iter_mut().enumerate() {
                    if k > 0 && matches!(self.tokens.get(self.pos).map(|t| &t.token), Some(Token::Comma)) {
                        self.pos += 1;
                    }
                    *x = self.number()?;
                }
                let scale = match self.word() {
                    Some("m") => 1.0,
                    Some("cm") => 0.01,
                    Some("mm") => 0.001,
                    _ => 0.0,
                };
                if scale > 0.0 {
                    self.pos += 1;
                    target.iter_mut().for_each(|x| *x *= scale);
                }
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
        while self.qualifier(amplitude, speed) {
            if self.word() == Some("and") && self.word_at(self.pos + 1).is_some_and(|w| is_qualifier(w) || w == "very" || w == "a") {
                self.pos += 1;
            }
        }
    }

    /// After "and": another limb for the previous articular order ("the left knee and the
    /// right knee"), if what follows is a limb and not a new order.
    fn another_limb(&mut self, previous: &Clause) -> Option<Result<Clause, LangError>> {
        let Clause::Order(Order::Articular { movement, amplitude, speed, angle, .. }) = previous else { return None };
        let start = self.pos;
        self.skip_determiners();
        let limb_follows = matches!(self.word(), Some("left" | "right" | "both" | "it")) || self.word().is_some_and(|w| BODY_PARTS.contains(&w));
        if !limb_follows {
            self.pos = start;
            return None;
        }
        let side = self.side();
        let part = match self.part() {
            Ok(p) => p,
            Err(e) => return Some(Err(e)),
        };
        let (mut own_amplitude, mut own_speed, mut own_angle) = (vec![], vec![], None);
        if let Err(e) = self.modifiers(&mut own_amplitude, &mut own_speed, &mut own_angle) {
            return Some(Err(e));
        }
        let amplitude = if own_amplitude.is_empty() { amplitude.clone() } else { own_amplitude };
        let speed = if own_speed.is_empty() { speed.clone() } else { own_speed };
        Some(Ok(Clause::Order(Order::Articular { movement: *movement, part, side, amplitude, speed, angle: own_angle.or(*angle) })))
    }
}

fn is_qualifier(w: &str) -> bool {
    AMPLITUDE_WORDS.iter().any(|(a, _)| *a == w) || SPEED_WORDS.iter().any(|(a, _)| *a == w)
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
    let mut steps: Vec<Vec<Clause>> = vec![vec![]];
    let mut and_before = false;
    loop {
        let previous = steps.last().and_then(|s| s.last()).cloned();
        let more = match previous.as_ref().filter(|_| and_before).and_then(|p| c.another_limb(p)) {
            Some(clause) => {
                let clause = clause?;
                match clause {
                    Clause::Order(Order::Articular { side: Some('b'), movement, part, amplitude, speed, angle }) => ['l', 'r']
                        .into_iter()
                        .map(|s| Clause::Order(Order::Articular { movement, part: part.clone(), side: Some(s), amplitude: amplitude.clone(), speed: speed.clone(), angle }))
                        .collect(),
                    other => vec![other],
                }
            }
            None => c.clause()?,
        };
        if let Some(s) = steps.last_mut() {
            // "flex the left knee and the right knee to 30 degrees": a trailing angle or
            // qualifier said for the last limb holds for the limbs of the same movement before.
            if let Some(Clause::Order(Order::Articular { movement, angle: Some(a), amplitude, speed, .. })) = more.last() {
                for c in s.iter_mut() {
                    if let Clause::Order(Order::Articular { movement: m, angle: earlier @ None, amplitude: am, speed: sp, .. }) = c {
                        if m == movement && am.is_empty() && sp.is_empty() {
                            *earlier = Some(*a);
                            am.clone_from(amplitude);
                            sp.clone_from(speed);
                        }
                    }
                }
            }
            s.extend(more);
        }
        and_before = false;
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
                    and_before = true;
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
