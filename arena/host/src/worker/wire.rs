//! The worker protocol on the wire: length-prefixed frames over a Unix socket pair, and the
//! compact little-endian encoding of what crosses them.
//!
//! A frame is a `u32` payload length followed by the payload; the payload's first byte is the
//! message tag. Numbers are little-endian and fixed-width, `f32` as its bits (so commands and
//! views cross exactly), strings and lists are a `u32` count followed by their items. The
//! parameters travel as postcard (serde, `f32` as bits) so a new parameter needs no change here.
//!
//! The parent never trusts what the worker sends: every count is bounded by the frame, every
//! enum value is checked, and a malformed reply is a [`WireError::Malformed`] (the worker is
//! then killed and the call recorded as a crash).

use std::{
    io,
    os::fd::{AsRawFd, OwnedFd},
    time::{Duration, Instant},
};

use abi_stable::std_types::RResult;
use plugins_sdk::{
    AgentState, AgentView, AllyInfo, Circle, Command, DebugMark, DebugSink, EnemyInfo, MapInfo,
    MatchInfo, Params, PluginInfo, RVec, Rect, Side, StrategyError, StrategyErrorKind, Task,
    TeamView, Vec2f,
};

/// Version of this protocol; a worker of another version is refused at its first message.
pub const PROTOCOL_VERSION: u32 = 2;

/// The largest frame either side accepts (a V64 view is a few hundred kB).
pub const MAX_FRAME: usize = 64 << 20;

/// What went wrong on a channel.
#[derive(Debug, thiserror::Error)]
pub enum WireError {
    /// The deadline passed before the frame was complete.
    #[error("no answer before the deadline")]
    Timeout,
    /// The other end closed its side.
    #[error("the channel was closed")]
    Closed,
    /// A frame or message that does not follow the protocol.
    #[error("malformed message: {0}")]
    Malformed(String),
    /// Reading or writing failed.
    #[error("{0}")]
    Io(#[from] io::Error),
}

fn malformed(what: impl Into<String>) -> WireError {
    WireError::Malformed(what.into())
}

/// One end of a worker channel: frames are read from `input` and written to `output`, both
/// blocking. The parent's ends are the two halves of a Unix socket pair, whose receive and send
/// timeouts ([`Channel::set_timeout`]) bound every call without a `poll` per message: a call
/// costs one `write` and one `read` on each side.
#[derive(Debug)]
pub struct Channel {
    input: OwnedFd,
    output: OwnedFd,
    buf: Vec<u8>,
    start: usize,
    end: usize,
    frame: Vec<u8>,
    spin: Duration,
}

/// How long a read polls for an answer before it blocks (see [`Channel::set_spin`]).
pub const DEFAULT_SPIN: Duration = Duration::from_micros(50);

/// A connected pair of Unix stream sockets, close-on-exec.
pub fn socket_pair() -> io::Result<(OwnedFd, OwnedFd)> {
    let mut fds = [0; 2];
    // SAFETY: socketpair fills two new descriptors that this function then owns.
    let r = unsafe {
        libc::socketpair(
            libc::AF_UNIX,
            libc::SOCK_STREAM | libc::SOCK_CLOEXEC,
            0,
            fds.as_mut_ptr(),
        )
    };
    if r != 0 {
        return Err(io::Error::last_os_error());
    }
    use std::os::fd::FromRawFd;
    // SAFETY: both were just created and are owned by nobody else.
    Ok(unsafe { (OwnedFd::from_raw_fd(fds[0]), OwnedFd::from_raw_fd(fds[1])) })
}

fn set_socket_timeout(fd: &OwnedFd, timeout: Option<Duration>) -> io::Result<()> {
    // Zero means no timeout; so does one too long for a timeval.
    let t = timeout.unwrap_or(Duration::ZERO);
    let mut tv = libc::timeval {
        tv_sec: libc::time_t::try_from(t.as_secs()).unwrap_or(0),
        tv_usec: t.subsec_micros() as libc::suseconds_t,
    };
    if tv.tv_sec == 0 && tv.tv_usec == 0 && !t.is_zero() {
        // Under a microsecond: one microsecond, not "no timeout".
        tv.tv_usec = 1;
    }
    for opt in [libc::SO_RCVTIMEO, libc::SO_SNDTIMEO] {
        // SAFETY: setsockopt with a timeval that lives for the duration of the call.
        let r = unsafe {
            libc::setsockopt(
                fd.as_raw_fd(),
                libc::SOL_SOCKET,
                opt,
                (&tv as *const libc::timeval).cast(),
                std::mem::size_of::<libc::timeval>() as libc::socklen_t,
            )
        };
        if r != 0 {
            return Err(io::Error::last_os_error());
        }
    }
    Ok(())
}

fn past(deadline: Option<Instant>) -> bool {
    deadline.is_some_and(|d| Instant::now() >= d)
}

impl Channel {
    /// A channel reading frames from `input` and writing them to `output`.
    pub fn new(input: OwnedFd, output: OwnedFd) -> io::Result<Channel> {
        Ok(Channel {
            input,
            output,
            buf: vec![0; 64 << 10],
            start: 0,
            end: 0,
            frame: Vec::with_capacity(64 << 10),
            spin: DEFAULT_SPIN,
        })
    }

    /// How long a read polls the socket (non-blocking, `MSG_DONTWAIT`) before it blocks.
    /// Most answers come back within a few microseconds; a blocked reader is woken by the
    /// scheduler, which on a virtual machine with idle cores costs ~100 µs per message, so a
    /// short poll makes a call several times faster at the price of at most `spin` of CPU per
    /// read. `Duration::ZERO` always blocks at once.
    pub fn set_spin(&mut self, spin: Duration) {
        self.spin = spin;
    }

    /// Polls for up to `self.spin` until bytes arrive; true when some were read into the
    /// buffer (false: nothing yet, or `input` is not a socket, and the caller blocks).
    fn poll_briefly(&mut self) -> Result<bool, WireError> {
        if self.spin.is_zero() {
            return Ok(false);
        }
        let t0 = Instant::now();
        loop {
            let free = &mut self.buf[self.end..];
            // SAFETY: receiving into a live, writable slice from a socket we own.
            let n = unsafe {
                libc::recv(
                    self.input.as_raw_fd(),
                    free.as_mut_ptr().cast(),
                    free.len(),
                    libc::MSG_DONTWAIT,
                )
            };
            if n > 0 {
                self.end += n as usize;
                return Ok(true);
            }
            if n == 0 {
                return Err(WireError::Closed);
            }
            let e = io::Error::last_os_error();
            match e.kind() {
                io::ErrorKind::WouldBlock | io::ErrorKind::Interrupted => {}
                // Not a socket (or any other surprise): leave it to the blocking read.
                _ => return Ok(false),
            }
            if t0.elapsed() >= self.spin {
                return Ok(false);
            }
            std::hint::spin_loop();
        }
    }

    /// Bounds every read and write from now on (`None`: no bound); both ends must be sockets.
    /// A read or write that waits longer fails with [`WireError::Timeout`].
    pub fn set_timeout(&mut self, timeout: Option<Duration>) -> io::Result<()> {
        set_socket_timeout(&self.input, timeout)?;
        set_socket_timeout(&self.output, timeout)
    }

    /// A fresh message buffer (reused between frames), tag written.
    pub fn begin(&mut self, tag: u8) -> Enc<'_> {
        self.frame.clear();
        self.frame.extend_from_slice(&[0, 0, 0, 0, tag]);
        Enc(&mut self.frame)
    }

    /// Sends the message started with [`Channel::begin`].
    pub fn send(&mut self, deadline: Option<Instant>) -> Result<(), WireError> {
        let len = self.frame.len() - 4;
        if len > MAX_FRAME {
            return Err(malformed(format!("message of {len} bytes is too large")));
        }
        self.frame[..4].copy_from_slice(&(len as u32).to_le_bytes());
        let mut off = 0;
        while off < self.frame.len() {
            let rest = &self.frame[off..];
            // SAFETY: sending from a live slice on a socket we own; MSG_NOSIGNAL turns a closed
            // peer into EPIPE instead of SIGPIPE.
            let n = unsafe {
                libc::send(
                    self.output.as_raw_fd(),
                    rest.as_ptr().cast(),
                    rest.len(),
                    libc::MSG_NOSIGNAL,
                )
            };
            if n >= 0 {
                off += n as usize;
                if off < self.frame.len() && past(deadline) {
                    return Err(WireError::Timeout);
                }
                continue;
            }
            let e = io::Error::last_os_error();
            match e.kind() {
                io::ErrorKind::Interrupted if !past(deadline) => {}
                io::ErrorKind::Interrupted | io::ErrorKind::WouldBlock => {
                    return Err(WireError::Timeout);
                }
                io::ErrorKind::BrokenPipe | io::ErrorKind::ConnectionReset => {
                    return Err(WireError::Closed);
                }
                _ => return Err(e.into()),
            }
        }
        Ok(())
    }

    /// Fills the buffer until it holds at least `need` unread bytes.
    fn fill(&mut self, need: usize, deadline: Option<Instant>) -> Result<(), WireError> {
        if self.end - self.start >= need {
            return Ok(());
        }
        if self.buf.len() - self.start < need {
            self.buf.copy_within(self.start..self.end, 0);
            self.end -= self.start;
            self.start = 0;
            if self.buf.len() < need {
                self.buf.resize(need, 0);
            }
        }
        while self.end - self.start < need {
            if self.poll_briefly()? {
                if self.end - self.start < need && past(deadline) {
                    return Err(WireError::Timeout);
                }
                continue;
            }
            let free = &mut self.buf[self.end..];
            // SAFETY: reading into a live, writable slice from a file descriptor we own.
            let n =
                unsafe { libc::read(self.input.as_raw_fd(), free.as_mut_ptr().cast(), free.len()) };
            if n > 0 {
                self.end += n as usize;
                // A peer that dribbles its answer does not get a new timeout per byte.
                if self.end - self.start < need && past(deadline) {
                    return Err(WireError::Timeout);
                }
                continue;
            }
            if n == 0 {
                return Err(WireError::Closed);
            }
            let e = io::Error::last_os_error();
            match e.kind() {
                io::ErrorKind::Interrupted if !past(deadline) => {}
                io::ErrorKind::Interrupted | io::ErrorKind::WouldBlock => {
                    return Err(WireError::Timeout);
                }
                io::ErrorKind::ConnectionReset => return Err(WireError::Closed),
                _ => return Err(e.into()),
            }
        }
        Ok(())
    }

    /// Reads the next frame; its tag and a decoder over the rest.
    pub fn recv(&mut self, deadline: Option<Instant>) -> Result<(u8, Dec<'_>), WireError> {
        self.fill(4, deadline)?;
        let len = u32::from_le_bytes(
            self.buf[self.start..self.start + 4]
                .try_into()
                .map_err(|_| malformed("short frame header"))?,
        ) as usize;
        if len == 0 || len > MAX_FRAME {
            return Err(malformed(format!("frame of {len} bytes")));
        }
        self.fill(4 + len, deadline)?;
        let payload = &self.buf[self.start + 4..self.start + 4 + len];
        self.start += 4 + len;
        if self.start == self.end {
            self.start = 0;
            self.end = 0;
        }
        Ok((payload[0], Dec(&payload[1..])))
    }
}

/// Writes a message's fields.
pub struct Enc<'a>(&'a mut Vec<u8>);

impl Enc<'_> {
    /// A byte.
    pub fn u8(&mut self, v: u8) -> &mut Self {
        self.0.push(v);
        self
    }
    /// A `u32`.
    pub fn u32(&mut self, v: u32) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// A `u64`.
    pub fn u64(&mut self, v: u64) -> &mut Self {
        self.0.extend_from_slice(&v.to_le_bytes());
        self
    }
    /// An `f32`, as its bits.
    pub fn f32(&mut self, v: f32) -> &mut Self {
        self.0.extend_from_slice(&v.to_bits().to_le_bytes());
        self
    }
    /// An `f64`, as its bits.
    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.0.extend_from_slice(&v.to_bits().to_le_bytes());
        self
    }
    /// Bytes with their length.
    pub fn bytes(&mut self, v: &[u8]) -> &mut Self {
        self.u32(v.len() as u32);
        self.0.extend_from_slice(v);
        self
    }
    /// A string with its length.
    pub fn str(&mut self, v: &str) -> &mut Self {
        self.bytes(v.as_bytes())
    }
    fn vec2(&mut self, v: Vec2f) -> &mut Self {
        self.f32(v.x).f32(v.y)
    }
    fn state(&mut self, s: &AgentState) -> &mut Self {
        self.u32(s.id).vec2(s.pos).vec2(s.vel).f32(s.heading)
    }
    fn enemy(&mut self, e: &EnemyInfo) -> &mut Self {
        self.u32(e.id).vec2(e.pos).vec2(e.vel).f32(e.heading)
    }
    /// A team view.
    pub fn view(&mut self, v: &TeamView) -> &mut Self {
        self.u32(v.step).u32(v.enemies_alive);
        self.u32(v.agents.len() as u32);
        for a in v.agents.iter() {
            self.state(&a.me).u8(task_code(a.task)).vec2(a.subgoal);
            self.u32(a.allies.len() as u32);
            for al in a.allies.iter() {
                self.state(&al.state)
                    .u8(task_code(al.task))
                    .vec2(al.subgoal);
            }
            self.u32(a.enemies.len() as u32);
            for e in a.enemies.iter() {
                self.enemy(e);
            }
        }
        self.u32(v.intel.len() as u32);
        for e in v.intel.iter() {
            self.enemy(e);
        }
        self
    }
    /// What a strategy learns when it is created.
    pub fn match_info(&mut self, m: &MatchInfo) -> Result<&mut Self, WireError> {
        let params = postcard::to_allocvec(&m.params)
            .map_err(|e| malformed(format!("cannot encode the parameters: {e}")))?;
        self.u32(m.scale)
            .u8(m.side as u8)
            .u64(m.seed)
            .bytes(&params);
        self.f32(m.map.width).f32(m.map.height);
        self.u32(m.map.rects.len() as u32);
        for r in m.map.rects.iter() {
            self.vec2(r.min).vec2(r.max);
        }
        self.u32(m.map.circles.len() as u32);
        for c in m.map.circles.iter() {
            self.vec2(c.center).f32(c.radius).u32(c.rect);
        }
        self.str(&m.config);
        Ok(self)
    }
    /// Commands.
    pub fn commands(&mut self, cs: &[Command]) -> &mut Self {
        self.u32(cs.len() as u32);
        for c in cs {
            self.u32(c.id)
                .f32(c.speed)
                .f32(c.heading)
                .u8(task_code(c.task))
                .vec2(c.subgoal);
        }
        self
    }
    /// A strategy's debug marks (labels, points, lines per command).
    pub fn debug_marks(&mut self, marks: &[DebugMark]) -> &mut Self {
        self.u32(marks.len() as u32);
        for m in marks {
            self.u32(m.id).str(&m.label).u32(m.points.len() as u32);
            for p in &m.points {
                self.vec2(*p);
            }
            self.u32(m.lines.len() as u32);
            for l in &m.lines {
                self.vec2(l.from).vec2(l.to);
            }
        }
        self
    }
    /// A call's outcome: 0, or 1 and the strategy's error.
    pub fn outcome(&mut self, r: &RResult<(), StrategyError>) -> &mut Self {
        match r {
            RResult::ROk(()) => self.u8(0),
            RResult::RErr(e) => self.u8(1).error(e),
        }
    }
    /// A strategy's error.
    pub fn error(&mut self, e: &StrategyError) -> &mut Self {
        self.u8(match e.kind {
            StrategyErrorKind::Panic => 0,
            StrategyErrorKind::Error => 1,
        })
        .str(&e.message)
    }
    /// Who a plugin is.
    pub fn info(&mut self, i: &PluginInfo) -> &mut Self {
        self.str(&i.name)
            .str(&i.version)
            .str(&i.sdk_version)
            .str(&i.description)
            .u8(u8::from(i.panic_unwind))
    }
}

fn task_code(t: Task) -> u8 {
    match t {
        Task::Search => 0,
        Task::Escape => 1,
        Task::Support => 2,
        Task::Chase => 3,
    }
}

fn task_of(code: u8) -> Result<Task, WireError> {
    Ok(match code {
        0 => Task::Search,
        1 => Task::Escape,
        2 => Task::Support,
        3 => Task::Chase,
        other => return Err(malformed(format!("task code {other}"))),
    })
}

/// Reads a message's fields; every read is bounds-checked.
pub struct Dec<'a>(&'a [u8]);

impl<'a> Dec<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], WireError> {
        if self.0.len() < n {
            return Err(malformed("message ends early"));
        }
        let (head, rest) = self.0.split_at(n);
        self.0 = rest;
        Ok(head)
    }
    /// A byte.
    pub fn u8(&mut self) -> Result<u8, WireError> {
        Ok(self.take(1)?[0])
    }
    /// A `u32`.
    pub fn u32(&mut self) -> Result<u32, WireError> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    /// A `u64`.
    pub fn u64(&mut self) -> Result<u64, WireError> {
        let b = self.take(8)?;
        let mut a = [0; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
    /// An `f32`.
    pub fn f32(&mut self) -> Result<f32, WireError> {
        self.u32().map(f32::from_bits)
    }
    /// An `f64`.
    pub fn f64(&mut self) -> Result<f64, WireError> {
        self.u64().map(f64::from_bits)
    }
    /// A count of items at least `item` bytes each, checked against what is left.
    fn count(&mut self, item: usize) -> Result<usize, WireError> {
        let n = self.u32()? as usize;
        if n.saturating_mul(item.max(1)) > self.0.len() {
            return Err(malformed(format!("{n} items do not fit in the message")));
        }
        Ok(n)
    }
    /// Bytes with their length.
    pub fn bytes(&mut self) -> Result<&'a [u8], WireError> {
        let n = self.count(1)?;
        self.take(n)
    }
    /// A string with its length (invalid UTF-8 is replaced).
    pub fn string(&mut self) -> Result<String, WireError> {
        Ok(String::from_utf8_lossy(self.bytes()?).into_owned())
    }
    fn vec2(&mut self) -> Result<Vec2f, WireError> {
        Ok(Vec2f::new(self.f32()?, self.f32()?))
    }
    fn state(&mut self) -> Result<AgentState, WireError> {
        Ok(AgentState {
            id: self.u32()?,
            pos: self.vec2()?,
            vel: self.vec2()?,
            heading: self.f32()?,
        })
    }
    fn enemy(&mut self) -> Result<EnemyInfo, WireError> {
        Ok(EnemyInfo {
            id: self.u32()?,
            pos: self.vec2()?,
            vel: self.vec2()?,
            heading: self.f32()?,
        })
    }
    /// A team view, into `v` (its vectors are reused).
    pub fn view_into(&mut self, v: &mut TeamView) -> Result<(), WireError> {
        v.step = self.u32()?;
        v.enemies_alive = self.u32()?;
        let n = self.count(29)?;
        v.agents.truncate(n);
        for i in 0..n {
            let me = self.state()?;
            let task = task_of(self.u8()?)?;
            let subgoal = self.vec2()?;
            if i == v.agents.len() {
                v.agents.push(AgentView {
                    me,
                    task,
                    subgoal,
                    allies: RVec::new(),
                    enemies: RVec::new(),
                });
            }
            let a = &mut v.agents[i];
            a.me = me;
            a.task = task;
            a.subgoal = subgoal;
            a.allies.clear();
            for _ in 0..self.count(33)? {
                a.allies.push(AllyInfo {
                    state: self.state()?,
                    task: task_of(self.u8()?)?,
                    subgoal: self.vec2()?,
                });
            }
            a.enemies.clear();
            for _ in 0..self.count(24)? {
                a.enemies.push(self.enemy()?);
            }
        }
        v.intel.clear();
        for _ in 0..self.count(24)? {
            v.intel.push(self.enemy()?);
        }
        Ok(())
    }
    /// What a strategy learns when it is created.
    pub fn match_info(&mut self) -> Result<MatchInfo, WireError> {
        let scale = self.u32()?;
        let side = match self.u8()? {
            0 => Side::Blue,
            1 => Side::Red,
            other => return Err(malformed(format!("side {other}"))),
        };
        let seed = self.u64()?;
        let params: Params = postcard::from_bytes(self.bytes()?)
            .map_err(|e| malformed(format!("parameters: {e}")))?;
        let (width, height) = (self.f32()?, self.f32()?);
        let mut rects = RVec::new();
        for _ in 0..self.count(16)? {
            rects.push(Rect {
                min: self.vec2()?,
                max: self.vec2()?,
            });
        }
        let mut circles = RVec::new();
        for _ in 0..self.count(16)? {
            circles.push(Circle {
                center: self.vec2()?,
                radius: self.f32()?,
                rect: self.u32()?,
            });
        }
        let config = self.string()?;
        Ok(MatchInfo {
            scale,
            side,
            seed,
            params,
            map: MapInfo {
                width,
                height,
                rects,
                circles,
            },
            config: config.into(),
        })
    }
    /// Commands, appended to `out`.
    pub fn commands_into(&mut self, out: &mut RVec<Command>) -> Result<(), WireError> {
        for _ in 0..self.count(21)? {
            out.push(Command {
                id: self.u32()?,
                speed: self.f32()?,
                heading: self.f32()?,
                task: task_of(self.u8()?)?,
                subgoal: self.vec2()?,
            });
        }
        Ok(())
    }
    /// Debug marks, written into `sink` through its own methods, so its limits (label length,
    /// shapes per command) hold whatever the worker sent.
    pub fn debug_marks_into(&mut self, sink: &mut DebugSink) -> Result<(), WireError> {
        for _ in 0..self.count(16)? {
            let id = self.u32()?;
            let label = self.string()?;
            sink.label(id, &label);
            for _ in 0..self.count(8)? {
                let p = self.vec2()?;
                sink.point(id, p);
            }
            for _ in 0..self.count(16)? {
                let (from, to) = (self.vec2()?, self.vec2()?);
                sink.line(id, from, to);
            }
        }
        Ok(())
    }
    /// A call's outcome ([`Enc::outcome`]): `None` for success, else the strategy's error.
    pub fn outcome(&mut self) -> Result<Option<StrategyError>, WireError> {
        match self.u8()? {
            0 => Ok(None),
            1 => Ok(Some(self.error()?)),
            other => Err(malformed(format!("outcome {other}"))),
        }
    }
    /// A strategy's error.
    pub fn error(&mut self) -> Result<StrategyError, WireError> {
        let kind = match self.u8()? {
            0 => StrategyErrorKind::Panic,
            1 => StrategyErrorKind::Error,
            other => return Err(malformed(format!("error kind {other}"))),
        };
        Ok(StrategyError {
            kind,
            message: self.string()?.into(),
        })
    }
    /// Who a plugin is.
    pub fn info(&mut self) -> Result<PluginInfo, WireError> {
        Ok(PluginInfo {
            name: self.string()?.into(),
            version: self.string()?.into(),
            sdk_version: self.string()?.into(),
            description: self.string()?.into(),
            panic_unwind: self.u8()? != 0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two connected channels.
    fn pair() -> (Channel, Channel) {
        let (x, y) = socket_pair().expect("socketpair");
        let a = Channel::new(x.try_clone().expect("dup"), x).expect("channel");
        let b = Channel::new(y.try_clone().expect("dup"), y).expect("channel");
        (a, b)
    }

    fn sample_view() -> TeamView {
        let st = |id: u32| AgentState {
            id,
            pos: Vec2f::new(1.5 + id as f32, -0.0),
            vel: Vec2f::new(f32::MIN_POSITIVE, 2.0),
            heading: -3.1,
        };
        let enemy = EnemyInfo {
            id: 7,
            pos: Vec2f::new(20.25, 3.0),
            vel: Vec2f::ZERO,
            heading: 1.0,
        };
        TeamView {
            step: 42,
            agents: (0..3)
                .map(|i| AgentView {
                    me: st(i),
                    task: Task::Chase,
                    subgoal: Vec2f::new(0.1, 0.2),
                    allies: (0..i)
                        .map(|j| AllyInfo {
                            state: st(j),
                            task: Task::Escape,
                            subgoal: Vec2f::new(9.0, 9.5),
                        })
                        .collect(),
                    enemies: vec![enemy; i as usize].into(),
                })
                .collect(),
            intel: vec![enemy; 2].into(),
            enemies_alive: 3,
        }
    }

    #[test]
    fn debug_marks_cross_and_keep_the_sinks_limits() {
        let (mut a, mut b) = pair();
        let mut sink = DebugSink::new();
        sink.label(2, "focus → #3")
            .line(2, Vec2f::new(1.0, 2.0), Vec2f::new(-3.5, 4.25))
            .point(2, Vec2f::new(0.5, 0.0));
        sink.point(0, Vec2f::new(7.0, 8.0));
        b.begin(3).debug_marks(sink.marks());
        b.send(None).expect("send");
        let (_, mut d) = a.recv(None).expect("recv");
        let mut got = DebugSink::new();
        d.debug_marks_into(&mut got).expect("decodes");
        assert_eq!(got.marks(), sink.marks());

        // A worker sending more than the SDK allows gets the SDK's limits applied.
        let long = DebugMark {
            id: 1,
            label: "x".repeat(500).into(),
            points: vec![Vec2f::ZERO; 100].into(),
            lines: RVec::new(),
        };
        b.begin(3).debug_marks(&[long]);
        b.send(None).expect("send");
        let (_, mut d) = a.recv(None).expect("recv");
        let mut got = DebugSink::new();
        d.debug_marks_into(&mut got).expect("decodes");
        let m = &got.marks()[0];
        assert!(m.label.chars().count() <= plugins_sdk::MAX_LABEL_CHARS);
        assert!(m.points.len() <= plugins_sdk::MAX_SHAPES);
    }

    #[test]
    fn views_commands_and_match_info_cross_bit_for_bit() {
        let (mut a, mut b) = pair();
        let view = sample_view();
        a.begin(7).view(&view);
        a.send(None).expect("send");
        let (tag, mut d) = b.recv(None).expect("recv");
        assert_eq!(tag, 7);
        let mut got = TeamView::default();
        d.view_into(&mut got).expect("decodes");
        assert_eq!(got, view);
        // Reusing the target keeps it exact when the view shrinks.
        let mut small = view.clone();
        small.agents.truncate(1);
        a.begin(7).view(&small);
        a.send(None).expect("send");
        let (_, mut d) = b.recv(None).expect("recv");
        d.view_into(&mut got).expect("decodes");
        assert_eq!(got, small);

        let cmds = vec![
            Command::stand(0, Vec2f::new(1.0, 2.0), 0.5),
            Command {
                id: 1,
                speed: f32::NAN,
                heading: f32::INFINITY,
                task: Task::Support,
                subgoal: Vec2f::new(-1.0, 1e-30),
            },
        ];
        b.begin(9).commands(&cmds);
        b.send(None).expect("send");
        let (_, mut d) = a.recv(None).expect("recv");
        let mut out = RVec::new();
        d.commands_into(&mut out).expect("decodes");
        assert_eq!(out.len(), 2);
        assert_eq!(out[0], cmds[0]);
        assert!(out[1].speed.is_nan() && out[1].heading == f32::INFINITY);

        let mut params = Params::default();
        params.hang_limit = 0.123_456_79;
        params.sensor_noise = 0.1;
        let info = MatchInfo {
            scale: 5,
            side: Side::Red,
            seed: u64::MAX - 3,
            params,
            map: MapInfo {
                width: 30.0,
                height: 20.0,
                rects: vec![Rect {
                    min: Vec2f::new(1.0, 2.0),
                    max: Vec2f::new(3.0, 4.0),
                }]
                .into(),
                circles: vec![Circle {
                    center: Vec2f::new(1.5, 2.5),
                    radius: 0.3,
                    rect: 0,
                }]
                .into(),
            },
            config: "fault = \"x\"".into(),
        };
        a.begin(1).match_info(&info).expect("encodes");
        a.send(None).expect("send");
        let (_, mut d) = b.recv(None).expect("recv");
        let got = d.match_info().expect("decodes");
        assert_eq!(got.params, info.params);
        assert_eq!(got.map, info.map);
        assert_eq!(
            (got.scale, got.side, got.seed),
            (5, Side::Red, u64::MAX - 3)
        );
        assert_eq!(got.config, info.config);
    }

    #[test]
    fn lies_about_counts_and_enums_are_malformed_not_panics() {
        let mut big = Vec::new();
        Enc(&mut big).u32(1_000_000);
        assert!(matches!(
            Dec(&big).commands_into(&mut RVec::new()),
            Err(WireError::Malformed(_))
        ));
        let mut bad_task = Vec::new();
        Enc(&mut bad_task)
            .u32(1)
            .u32(0)
            .f32(0.0)
            .f32(0.0)
            .u8(9)
            .f32(0.0)
            .f32(0.0);
        assert!(matches!(
            Dec(&bad_task).commands_into(&mut RVec::new()),
            Err(WireError::Malformed(_))
        ));
        assert!(Dec(&[1, 2]).u32().is_err());
    }

    #[test]
    fn a_silent_peer_times_out_and_a_closed_one_is_closed() {
        let (mut a, b) = pair();
        a.set_timeout(Some(Duration::from_millis(30)))
            .expect("timeout");
        let t0 = Instant::now();
        let deadline = t0 + Duration::from_millis(30);
        assert!(matches!(a.recv(Some(deadline)), Err(WireError::Timeout)));
        assert!(t0.elapsed() >= Duration::from_millis(25));
        drop(b);
        assert!(matches!(a.recv(None), Err(WireError::Closed)));
        a.begin(1).u32(3);
        assert!(matches!(a.send(None), Err(WireError::Closed)));
    }
}
