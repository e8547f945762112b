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

}  // namespace

Tree::Tree(std::vector<TreeMember> members, std::vector<TreeConnection> connections, std::vector<TreePort> outputs)
    : members_(std::move(members)), connections_(std::move(connections)) {
    const std::size_t m = members_.size();
    if (m == 0) fail("a FIS tree needs at least one member");
    for (std::size_t i = 0; i < m; ++i) {
        const auto& mem = members_[i];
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
            if (members_[j].name == mem.name)
                fail("members " + std::to_string(j) + " and " + std::to_string(i) + " are both named '" + mem.name +
                     "'");
    }

    // fed[m][i]: the connection feeding input i of member m, or none.
    constexpr std::size_t kNone = static_cast<std::size_t>(-1);
    std::vector<std::vector<std::size_t>> fed(m);
    for (std::size_t i = 0; i < m; ++i) fed[i].assign(members_[i].system->n_inputs(), kNone);
    std::vector<std::vector<char>> read(m);  // read[m][k]: some connection reads output k of member m
    for (std::size_t i = 0; i < m; ++i) read[i].assign(members_[i].system->n_outputs(), 0);
    for (std::size_t k = 0; k < connections_.size(); ++k) {
        const auto& c = connections_[k];
        check_port(members_, c.from, true, where(k) + " (from)");
        check_port(members_, c.to, false, where(k) + " (to)");
        std::size_t& f = fed[c.to.member][c.to.variable];
        if (f != kNone)
            fail(where(k) + ": input " + port_name(members_, c.to, false) + " is already fed by " + where(f) +
                 " (an input takes one connection)");
        f = k;
        read[c.from.member][c.from.variable] = 1;
    }

    // Kahn's order, the lowest ready member first, so that the order depends on the wiring alone.
    std::vector<std::size_t> waiting(m, 0);
    std::vector<std::vector<std::size_t>> feeds(m);  // feeds[p]: the members p's outputs go to, once per connection
    for (const auto& c : connections_) {
        ++waiting[c.to.member];
        feeds[c.from.member].push_back(c.to.member);
    }
    std::vector<char> done(m, 0);
    while (order_.size() < m) {
        std::size_t next = kNone;
        for (std::size_t i = 0; i < m && next == kNone; ++i)
            if (!done[i] && waiting[i] == 0) next = i;
        if (next == kNone) {
            // Every member left waits on another left: walk back along feeding connections until a member repeats.
            std::size_t at = 0;
            while (done[at]) ++at;
            std::vector<std::size_t> path, via;  // via[i]: the connection that feeds path[i]
            std::vector<char> on(m, 0);
            while (!on[at]) {
                on[at] = 1;
                path.push_back(at);
                std::size_t from = kNone;
                for (std::size_t k = 0; k < connections_.size() && from == kNone; ++k)
                    if (connections_[k].to.member == at && !done[connections_[k].from.member]) {
                        from = connections_[k].from.member;
                        via.push_back(k);
                    }
                at = from;
            }
            // path runs against the flow, from a member to the one feeding it; print the cycle with the flow.
            std::string text = "'" + members_[at].name + "'";
            const std::size_t first = static_cast<std::size_t>(std::find(path.begin(), path.end(), at) - path.begin());
            for (std::size_t r = path.size(); r-- > first;)
                text += " -> '" + members_[path[r]].name + "' (" + where(via[r]) + ")";
            fail("the connections form a cycle: " + text + " (a FIS tree is evaluated member after member)");
        }
        done[next] = 1;
        order_.push_back(next);
        for (std::size_t to : feeds[next]) --waiting[to];
    }

    // The row buffer: tree inputs first, then each member's outputs.
    for (std::size_t i = 0; i < m; ++i)
        for (std::size_t v = 0; v < fed[i].size(); ++v)
            if (fed[i][v] == kNone) {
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
        feed_[i].resize(fed[i].size());
        for (std::size_t v = 0; v < fed[i].size(); ++v) {
            const std::size_t k = fed[i][v];
            feed_[i][v] = k == kNone ? next_input++ : output_at_[connections_[k].from.member] + connections_[k].from.variable;
        }
    }

    if (outputs.empty()) {
        for (std::size_t i = 0; i < m; ++i)
            for (std::size_t k = 0; k < read[i].size(); ++k)
                if (!read[i][k]) output_ports_.push_back({i, k});
    } else {
        for (std::size_t k = 0; k < outputs.size(); ++k) {
            check_port(members_, outputs[k], true, "tree output " + std::to_string(k));
            for (std::size_t j = 0; j < k; ++j)
                if (outputs[j].member == outputs[k].member && outputs[j].variable == outputs[k].variable)
                    fail("tree outputs " + std::to_string(j) + " and " + std::to_string(k) + " are both " +
                         port_name(members_, outputs[k], true));
        }
        output_ports_ = std::move(outputs);
    }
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
