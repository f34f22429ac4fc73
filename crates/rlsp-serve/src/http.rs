//! The study's requests: the token, the page's own origin, a size limit,
//! three paths, and JSON in and out.

use crate::token::same;
use crate::{state, Shared};
use rlsp::queries::log::{now, LoggedAnswer};
use rlsp::RlspError;
use serde_json::{json, Value};
use std::io::Read;
use std::sync::atomic::Ordering;
use tiny_http::{Header, Method, Request, Response};

/// The page, one self-contained file.
const PAGE: &str = include_str!("page.html");

/// The largest request body read (`{"choice": "cannot-tell"}` is 25
/// bytes).
const BODY_LIMIT: usize = 4096;

/// The session's token, from the `token` query parameter (as the printed
/// URL carries it) or an `X-Rlsp-Token` header.
fn token_of(request: &Request) -> Option<String> {
    let query = request.url().split_once('?').map_or("", |(_, q)| q);
    query
        .split('&')
        .find_map(|pair| pair.strip_prefix("token="))
        .map(str::to_string)
        .or_else(|| header(request, "X-Rlsp-Token").map(str::to_string))
}

fn header<'r>(request: &'r Request, name: &'static str) -> Option<&'r str> {
    request
        .headers()
        .iter()
        .find(|h| h.field.equiv(name))
        .map(|h| h.value.as_str())
}

fn with_headers<R: Read>(mut response: Response<R>, content_type: &str) -> Response<R> {
    for (field, value) in [
        ("Content-Type", content_type),
        ("Cache-Control", "no-store"),
        // The token is in the page's URL: no other site may see it.
        ("Referrer-Policy", "no-referrer"),
        ("X-Content-Type-Options", "nosniff"),
        (
            "Content-Security-Policy",
            "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:; connect-src 'self'; base-uri 'none'; form-action 'none'",
        ),
    ] {
        let h = Header::from_bytes(field.as_bytes(), value.as_bytes()).expect("ASCII header");
        response = response.with_header(h);
    }
    response
}

fn send_json(request: Request, status: u16, body: &Value) {
    let response = Response::from_string(body.to_string()).with_status_code(status);
    // A client that went away is no fault of the study's.
    let _ = request.respond(with_headers(response, "application/json; charset=utf-8"));
}

fn refuse(request: Request, status: u16, error: &str) {
    send_json(request, status, &json!({ "error": error }));
}

/// Answers one request.
pub(crate) fn handle(shared: &Shared<'_, '_>, mut request: Request) {
    // A body declared too large is refused before anything is read.
    if request.body_length().is_some_and(|n| n > BODY_LIMIT) {
        return refuse(
            request,
            413,
            "the request is too large: send {\"choice\": ID}",
        );
    }
    // Compare the given token with every session's, all the way through,
    // so that timing tells nothing of which one came close.
    let given = token_of(&request).unwrap_or_default();
    let mut session = None;
    for (i, token) in shared.tokens.iter().enumerate() {
        if same(&given, token) {
            session = Some(i);
        }
    }
    let Some(i) = session else {
        return refuse(
            request,
            403,
            "a session's token is needed: open the URL the study printed, with its ?token=",
        );
    };
    let path = request.url().split('?').next().unwrap_or("").to_string();
    match (request.method(), path.as_str()) {
        (Method::Get, "/") => {
            let response = Response::from_string(PAGE);
            let _ = request.respond(with_headers(response, "text/html; charset=utf-8"));
        }
        (Method::Get, "/api/state") => {
            let state = state_of(shared, i);
            send_json(request, 200, &state);
        }
        (Method::Post, "/api/answer") => {
            if let Some(origin) = header(&request, "Origin") {
                let own = header(&request, "Host").map(|h| format!("http://{h}"));
                if own.as_deref() != Some(origin) {
                    return refuse(
                        request,
                        403,
                        "an answer must come from the study's own page",
                    );
                }
            }
            let mut body = Vec::new();
            let read = request
                .as_reader()
                .take(BODY_LIMIT as u64 + 1)
                .read_to_end(&mut body);
            if read.is_err() {
                return refuse(request, 400, "the request's body could not be read");
            }
            if body.len() > BODY_LIMIT {
                return refuse(
                    request,
                    413,
                    "the request is too large: send {\"choice\": ID}",
                );
            }
            let (status, reply) = answer(shared, i, &body);
            send_json(request, status, &reply);
        }
        (_, "/" | "/api/state" | "/api/answer") => {
            refuse(request, 405, "GET / and /api/state, POST /api/answer")
        }
        _ => refuse(
            request,
            404,
            "no such page: the study serves /, /api/state and /api/answer",
        ),
    }
}

/// Session `i`'s state as last rendered, behind its own lock: a request
/// for it waits for no update.
fn state_of(shared: &Shared<'_, '_>, i: usize) -> Value {
    shared.states[i]
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .clone()
}

fn lock<'a, 'p, 's>(
    shared: &'a Shared<'p, 's>,
    i: usize,
) -> std::sync::MutexGuard<'a, crate::Slot<'s>> {
    shared.slots[i]
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Takes session `i`'s reply in `body`: the status and the JSON to send.
fn answer(shared: &Shared<'_, '_>, i: usize, body: &[u8]) -> (u16, Value) {
    let mut guard = lock(shared, i);
    let slot = &mut *guard;
    let bad = |status: u16, error: String| {
        (
            status,
            json!({"error": error, "state": state_of(shared, i)}),
        )
    };
    let body = serde_json::from_slice::<Value>(body).ok();
    let choice = body
        .as_ref()
        .and_then(|v| v.get("choice").and_then(Value::as_str).map(str::to_string));
    let Some(choice) = choice else {
        return bad(
            400,
            "the body must be JSON {\"choice\": ID}, ID one of the question's choices".into(),
        );
    };
    if slot.error.is_some() {
        return bad(
            400,
            "the session ended with an error: no question is asked".into(),
        );
    }
    // An answer may say which question it answers (the page does): a
    // second click, or a request sent again, then answers nothing else.
    if let Some(r) = body.as_ref().and_then(|v| v.get("round")) {
        let asked = slot.study.answered() + 1;
        if slot.study.done() || r.as_u64() != Some(asked as u64) {
            let now = match slot.study.done() {
                true => "none (the study is done)".to_string(),
                false => asked.to_string(),
            };
            return bad(
                409,
                format!("the answer is to question {r}, but the question asked is {now}"),
            );
        }
    }
    let log = shared.log.as_ref();
    let replied = slot.study.reply(&choice, |r| {
        let Some(log) = log else { return Ok(()) };
        let answer = LoggedAnswer {
            line: 0,
            session: i + 1,
            round: r.round,
            question: r.query.text.clone(),
            kind: r.query.question.clone(),
            choice: r.choice.to_string(),
            time: now(),
        };
        log.lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .write(&answer)
            .map_err(Kept::Log)
    });
    let status = match replied {
        Ok(()) => 200,
        // Refused before anything changed: ask the same question again.
        Err(Kept::Rlsp(e)) if e.option() == Some(rlsp::Opt::Answers) => {
            return bad(400, message(&e));
        }
        Err(Kept::Log(e)) => return bad(500, message(&e)),
        // The reply is logged but the update failed (the inference
        // running again): the session ends with the error, as a simulated
        // session would.
        Err(Kept::Rlsp(e)) => {
            slot.error = Some(e);
            500
        }
    };
    let error = slot.error.as_ref().map(message);
    let reply = state::state(shared.problem, &slot.study, i + 1, error.as_deref());
    *shared.states[i]
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner) = reply.clone();
    if slot.study.done() || slot.error.is_some() {
        shared.done[i].store(true, Ordering::Release);
    }
    drop(guard);
    if shared.all_done() {
        shared.finished.store(true, Ordering::Release);
    }
    (status, reply)
}

/// The API's spelling of options: the reply is its `choice`; the others
/// as the library writes them.
const API: rlsp::option::Spelling = rlsp::option::Spelling {
    option: |opt| match opt {
        rlsp::Opt::Answers => "`choice`".into(),
        other => other.to_string(),
    },
    setting: |opt, value| match opt {
        rlsp::Opt::Answers => format!("`choice = {value}`"),
        other => other.set_to(value),
    },
};

/// An error in the library's words, options in the API's spelling.
pub(crate) fn message(e: &RlspError) -> String {
    e.render(&API)
}

/// Why a reply was not taken.
enum Kept {
    Rlsp(RlspError),
    Log(RlspError),
}

impl From<RlspError> for Kept {
    fn from(e: RlspError) -> Self {
        Kept::Rlsp(e)
    }
}
