// FIS trees (fpid/fuzzy/tree.hpp): the wiring checked and ordered once, at construction; evaluation copies
// numbers between the members' own evaluations and computes nothing of its own.
#include "fpid/fuzzy/tree.hpp"

#include <algorithm>
#include <string>

#include "../util/errors.hpp"
#include "fpid/fuzzy/engine.hpp"
#include "fpid/util/parallel.hpp"

namespace fpid::fuzzy {

namespace {

using fpid::detail::fail;

std::string port_name(const std::vector<TreeMember>& members, const TreePort& p, bool output) {
    const Flc& s = *members[p.member].system;
    if (!output) return members[p.member].name + "/" + s.inputs()[p.variable].name;
    // Flc has no output variables; a type-1 member's spec names them.
    if (const Engine* e = s.as_type1()) return members[p.member].name + "/" + e->spec().outputs[p.variable].name;
    return members[p.member].name + "/output " + std::to_string(p.variable + 1);
}

// "connection k (from -> to)" for messages, the indices 1-based as MATLAB numbers variables.
std::string where(std::size_t k) { return "connection " + std::to_string(k + 1); }

void check_port(const std::vector<TreeMember>& members, const TreePort& p, bool output, const std::string& at) {
    if (p.member >= members.size())
        fail(at + ": member " + std::to_string(p.member) + " does not exist (the tree has " +
             std::to_string(members.size()) + " members)");
    const Flc& s = *members[p.member].system;
    const std::size_t n = output ? s.n_outputs() : s.n_inputs();
    if (p.variable >= n)
        fail(at + ": member '" + members[p.member].name + "' has no " + (output ? "output " : "input ") +
             std::to_string(p.variable) + " (it has " + std::to_string(n) + (output ? " outputs)" : " inputs)"));
}

constexpr std::size_t kNone = static_cast<std::size_t>(-1);

void check_members(const std::vector<TreeMember>& members) {
    const std::size_t m = members.size();
    if (m == 0) fail("a FIS tree needs at least one member");
    for (std::size_t i = 0; i < m; ++i) {
        const auto& mem = members[i];
        const std::string at = "member " + std::to_string(i) + " ('" + mem.name + "')";
        if (mem.name.empty()) fail("member " + std::to_string(i) + ": the name is empty");
        if (mem.name.find('/') != std::string::npos)
            fail(at + ": a member name cannot hold '/' (ports are written member/variable)");
        if (!mem.system) fail(at + ": no system");
        // A nested tree would share the evaluation's per-thread buffers with its parent (MATLAB nests none).
        if (dynamic_cast<const Tree*>(mem.system.get())) fail(at + ": a member cannot itself be a FIS tree");
        if (mem.system->n_inputs() == 0 || mem.system->n_outputs() == 0)
            fail(at + ": a member needs at least one input and one output (it has " +
                 std::to_string(mem.system->n_inputs()) + " and " + std::to_string(mem.system->n_outputs()) + ")");
        for (std::size_t j = 0; j < i; ++j)
            if (members[j].name == mem.name)
                fail("members " + std::to_string(j) + " and " + std::to_string(i) + " are both named '" + mem.name +
                     "'");
    }
}

// What the connections feed and read, each checked: fed[m][i] is the connection feeding input i of member m, or
// kNone; read[m][k] is set when some connection reads output k of member m.
struct Wiring {
    std::vector<std::vector<std::size_t>> fed;
    std::vector<std::vector<char>> read;
};

Wiring wiring_of(const std::vector<TreeMember>& members, const std::vector<TreeConnection>& connections) {
    const std::size_t m = members.size();
    Wiring w;
    w.fed.resize(m);
    w.read.resize(m);
    for (std::size_t i = 0; i < m; ++i) {
        w.fed[i].assign(members[i].system->n_inputs(), kNone);
        w.read[i].assign(members[i].system->n_outputs(), 0);
    }
    for (std::size_t k = 0; k < connections.size(); ++k) {
        const auto& c = connections[k];
        check_port(members, c.from, true, where(k) + " (from)");
        check_port(members, c.to, false, where(k) + " (to)");
        std::size_t& f = w.fed[c.to.member][c.to.variable];
        if (f != kNone)
            fail(where(k) + ": input " + port_name(members, c.to, false) + " is already fed by " + where(f) +
                 " (an input takes one connection)");
        f = k;
        w.read[c.from.member][c.from.variable] = 1;
    }
    return w;
}

// Called when every member not yet ordered (done[i] == 0) waits on another of them: walks back along feeding
// connections until a member repeats, and names that cycle.
[[noreturn]] void fail_cycle(const std::vector<TreeMember>& members, const std::vector<TreeConnection>& connections,
                             const std::vector<char>& done) {
    std::size_t at = 0;
    while (done[at]) ++at;
    std::vector<std::size_t> path, via;  // via[i]: the connection that feeds path[i]
    std::vector<char> on(members.size(), 0);
    while (!on[at]) {
        on[at] = 1;
        path.push_back(at);
        std::size_t from = kNone;
        for (std::size_t k = 0; k < connections.size() && from == kNone; ++k)
            if (connections[k].to.member == at && !done[connections[k].from.member]) {
                from = connections[k].from.member;
                via.push_back(k);
            }
        at = from;
    }
    // path runs against the flow, from a member to the one feeding it; print the cycle with the flow.
    std::string text = "'" + members[at].name + "'";
    const std::size_t first = static_cast<std::size_t>(std::find(path.begin(), path.end(), at) - path.begin());
    for (std::size_t r = path.size(); r-- > first;)
        text += " -> '" + members[path[r]].name + "' (" + where(via[r]) + ")";
    fail("the connections form a cycle: " + text + " (a FIS tree is evaluated member after member)");
}

// Kahn's order, the lowest ready member first, so that the order depends on the wiring alone.
std::vector<std::size_t> evaluation_order(const std::vector<TreeMember>& members,
                                          const std::vector<TreeConnection>& connections) {
    const std::size_t m = members.size();
    std::vector<std::size_t> waiting(m, 0), order;
    std::vector<std::vector<std::size_t>> feeds(m);  // feeds[p]: the members p's outputs go to, once per connection
    for (const auto& c : connections) {
        ++waiting[c.to.member];
        feeds[c.from.member].push_back(c.to.member);
    }
    std::vector<char> done(m, 0);
    while (order.size() < m) {
        std::size_t next = kNone;
        for (std::size_t i = 0; i < m && next == kNone; ++i)
            if (!done[i] && waiting[i] == 0) next = i;
        if (next == kNone) fail_cycle(members, connections, done);
        done[next] = 1;
        order.push_back(next);
        for (std::size_t to : feeds[next]) --waiting[to];
    }
    return order;
}

// The tree's outputs: as given (each checked, none twice), or else every member output no connection reads.
std::vector<TreePort> tree_outputs(const std::vector<TreeMember>& members, const Wiring& w,
                                   std::vector<TreePort> outputs) {
    if (outputs.empty()) {
        for (std::size_t i = 0; i < members.size(); ++i)
            for (std::size_t k = 0; k < w.read[i].size(); ++k)
                if (!w.read[i][k]) outputs.push_back({i, k});
        return outputs;
    }
    for (std::size_t k = 0; k < outputs.size(); ++k) {
        check_port(members, outputs[k], true, "tree output " + std::to_string(k));
        for (std::size_t j = 0; j < k; ++j)
            if (outputs[j].member == outputs[k].member && outputs[j].variable == outputs[k].variable)
                fail("tree outputs " + std::to_string(j) + " and " + std::to_string(k) + " are both " +
                     port_name(members, outputs[k], true));
    }
    return outputs;
}

}  // namespace

Tree::Tree(std::vector<TreeMember> members, std::vector<TreeConnection> connections, std::vector<TreePort> outputs)
    : members_(std::move(members)), connections_(std::move(connections)) {
    check_members(members_);
    const std::size_t m = members_.size();
    const Wiring w = wiring_of(members_, connections_);
    order_ = evaluation_order(members_, connections_);

    // The row buffer: tree inputs first, then each member's outputs.
    for (std::size_t i = 0; i < m; ++i)
        for (std::size_t v = 0; v < w.fed[i].size(); ++v)
            if (w.fed[i][v] == kNone) {
                input_ports_.push_back({i, v});
                Variable var = members_[i].system->inputs()[v];
                var.name = members_[i].name + "/" + var.name;
                inputs_.push_back(std::move(var));
            }
    width_ = input_ports_.size();
    output_at_.resize(m);
    for (std::size_t i = 0; i < m; ++i) {
        output_at_[i] = width_;
        width_ += members_[i].system->n_outputs();
    }
    feed_.resize(m);
    std::size_t next_input = 0;
    for (std::size_t i = 0; i < m; ++i) {
        feed_[i].resize(w.fed[i].size());
        for (std::size_t v = 0; v < w.fed[i].size(); ++v) {
            const std::size_t k = w.fed[i][v];
            feed_[i][v] = k == kNone ? next_input++ : output_at_[connections_[k].from.member] + connections_[k].from.variable;
        }
    }
    output_ports_ = tree_outputs(members_, w, std::move(outputs));
    for (const auto& p : output_ports_) result_.push_back(output_at_[p.member] + p.variable);
}

void Tree::run_rows(const double* X, std::size_t n, double* Y, std::vector<double>& buf, std::vector<double>& in,
                    std::vector<double>& out) const {
    const std::size_t ni = n_inputs(), no = n_outputs();
    buf.resize(n * width_);
    for (std::size_t r = 0; r < n; ++r) std::copy(X + r * ni, X + (r + 1) * ni, buf.data() + r * width_);
    for (std::size_t m : order_) {
        const Flc& s = *members_[m].system;
        const std::size_t mi = s.n_inputs(), mo = s.n_outputs();
        const auto& feed = feed_[m];
        in.resize(n * mi);
        out.resize(n * mo);
        for (std::size_t r = 0; r < n; ++r)
            for (std::size_t v = 0; v < mi; ++v) in[r * mi + v] = buf[r * width_ + feed[v]];
        if (const Engine* e = s.as_type1(); e && n > 1)
            e->evaluate_many(in.data(), n, out.data());
        else
            for (std::size_t r = 0; r < n; ++r) s.evaluate(in.data() + r * mi, out.data() + r * mo);
        for (std::size_t r = 0; r < n; ++r)
            std::copy(out.data() + r * mo, out.data() + (r + 1) * mo, buf.data() + r * width_ + output_at_[m]);
    }
    for (std::size_t r = 0; r < n; ++r)
        for (std::size_t k = 0; k < no; ++k) Y[r * no + k] = buf[r * width_ + result_[k]];
}

namespace {
struct TreeScratch {
    std::vector<double> buf, in, out;
};
TreeScratch& scratch() {
    thread_local TreeScratch s;
    return s;
}
}  // namespace

void Tree::evaluate(const double* x, double* y) const {
    TreeScratch& s = scratch();
    run_rows(x, 1, y, s.buf, s.in, s.out);
}

void Tree::evaluate_batch(const double* X, std::size_t n, double* Y, int threads) const {
    // The block of the type-1 batch evaluation (batch.cpp): each block is evaluated stage by stage on one thread.
    constexpr std::size_t kBlock = 256;
    const std::size_t ni = n_inputs(), no = n_outputs();
    parallel_blocks(n, kBlock, threads, [&](std::size_t b, std::size_t e) {
        if (e <= b) return;
        TreeScratch& s = scratch();
        run_rows(X + b * ni, e - b, Y + b * no, s.buf, s.in, s.out);
    });
}

}  // namespace fpid::fuzzy
