// A FIS tree (MATLAB's fistree): named member systems wired output-to-input, itself an Flc. The tree's inputs are
// the member inputs no connection feeds, member by member in the order given and each member's in its own order;
// its outputs are the member outputs no connection reads (in the same order) unless the caller lists them, and a
// listed output may also feed another member (an intermediate result). Values keep the units of the member
// variables they pass through: a connection copies a number, it converts nothing.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "fpid/fuzzy/flc.hpp"
#include "fpid/fuzzy/spec.hpp"

namespace fpid::fuzzy {

struct TreeMember {
    std::string name;  // unique in the tree, non-empty, without '/' (ports are written "member/variable")
    std::shared_ptr<const Flc> system;  // at least one input and one output
};

// One variable of one member: member indexes the tree's members, variable the member's inputs or outputs.
struct TreePort {
    std::size_t member = 0;
    std::size_t variable = 0;
};

// from: an output of one member; to: an input of another, which no other connection may feed.
struct TreeConnection {
    TreePort from;
    TreePort to;
};

class Tree final : public Flc {
public:
    // Throws std::invalid_argument naming the member and variable at fault: an unknown member or variable index,
    // an input fed twice, connections that form a cycle (a member feeding itself among them), an output listed
    // twice, a member without inputs or outputs, or a duplicate or malformed name. (The last member in order
    // always has an output no connection reads, so a tree always has an output.)
    // The members are shared, not copied: an Engine whose parameters change in place (a fit) changes the tree.
    Tree(std::vector<TreeMember> members, std::vector<TreeConnection> connections,
         std::vector<TreePort> outputs = {});

    std::size_t n_inputs() const override { return input_ports_.size(); }
    std::size_t n_outputs() const override { return output_ports_.size(); }
    // The tree's inputs: copies of the member input variables, named "member/variable".
    const std::vector<Variable>& inputs() const override { return inputs_; }
    const std::vector<TreeMember>& members() const { return members_; }
    const std::vector<TreeConnection>& connections() const { return connections_; }
    const std::vector<TreePort>& input_ports() const { return input_ports_; }    // [tree input] -> member input
    const std::vector<TreePort>& output_ports() const { return output_ports_; }  // [tree output] -> member output
    // The members in the order they are evaluated: each after every member that feeds it, ties by member index.
    const std::vector<std::size_t>& order() const { return order_; }

    // x: n_inputs values, y: n_outputs values. Thread-safe; each member gives the bits of its own evaluate().
    void evaluate(const double* x, double* y) const override;
    // Row-major X[n][n_inputs] -> Y[n][n_outputs], rows in blocks over `threads` (<= 0: all hardware threads);
    // within a block the members run stage by stage, a type-1 member on the whole block at once (evaluate_many),
    // with the same bits as n calls of evaluate().
    void evaluate_batch(const double* X, std::size_t n, double* Y, int threads = 0) const override;

private:
    // Each row's values in one buffer of width_ numbers: the tree inputs, then every member's outputs
    // (output k of member m at output_at_[m] + k).
    void run_rows(const double* X, std::size_t n, double* Y, std::vector<double>& buf, std::vector<double>& in,
                  std::vector<double>& out) const;

    std::vector<TreeMember> members_;
    std::vector<TreeConnection> connections_;
    std::vector<TreePort> input_ports_, output_ports_;
    std::vector<Variable> inputs_;
    std::vector<std::size_t> order_;
    std::vector<std::size_t> output_at_;          // [member]: where its outputs start in a row's buffer
    std::vector<std::vector<std::size_t>> feed_;  // [member][input]: the buffer index the input reads
    std::vector<std::size_t> result_;             // [tree output]: the buffer index it reads
    std::size_t width_ = 0;
};

}  // namespace fpid::fuzzy
